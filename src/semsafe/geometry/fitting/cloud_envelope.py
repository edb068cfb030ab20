"""Envelopes of a measured object cloud of any size: fit a subsample, then hold the whole cloud.

A fused map cloud has 5,000-20,000 points per object; the union fit (``fit_union``) needs
about 2,000 to find the parts and costs more than linearly in the points. So the fit sees a
seeded random subsample of at most ``fit_points`` (with, for an object resting on a support,
its unseen foot filled in down to the support, ``grounded``), and, when the cameras' positions
are known, up to half as many far ends of the space behind the visible surface that no camera
saw (``unseen_space``: what the object may fill), and afterwards every envelope is grown
(``grown_to_contain``, every scale by the same delta) until the union holds

* every dense point of the full cloud (not isolated by ``sparse_outliers`` over the full
  cloud): a point the subsample missed, or one of the noise tail the fit's inflation rule
  leaves out, gets to the part whose fitted surface passes nearest;
* for a grounded object, its filled-in foot down to the support: the bottom is never seen,
  and without this the envelope could stop a noise margin short of the table top;
* every far end of the unseen space: with the visible point it starts from, the segment
  between them (convex parts), so the envelope holds the object whenever ``unseen_space``'s
  guarantee holds. Without viewpoints the unseen side is only what the fit's size prior gives
  it, and ``unseen`` says so (-1).

The result reports the fit's time and the coverage of the full cloud's dense points (1.0,
unless an envelope could not grow: then the figure says so). ``fit_clouds`` fits a whole map,
in parallel processes if asked.
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from semsafe.geometry.fitting.hull_enclosure import enclosing_grown_hull
from semsafe.geometry.fitting.single_fit import grown_to_contain, nearest_neighbours, sparse_outliers
from semsafe.geometry.fitting.union_fit import UnionFit, fit_union, inside_union
from semsafe.geometry.fitting.unseen_space import unseen_ends
from semsafe.geometry.fitting.viewpoint import Viewpoint, positions
from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.worker_pool import worker_pool

FIT_POINTS = 2000
EDGE_SPACINGS = 1.0
"""Point spacings by which the hull over the unseen space is grown (``_with_unseen_space``)."""


@dataclass(frozen=True)
class CloudEnvelope:
    """The envelopes of one object cloud and how they were made.

    Attributes:
        envelopes: The union's parts, each holding its share of the full cloud (module doc).
        union: The fit on the subsample (its parts' ``envelope`` before the growth).
        points: Points of the full cloud.
        fitted_points: Points the union was fitted to (the subsample and any filled-in foot).
        coverage: Fraction of the full cloud's dense points inside the envelopes.
        fit_s: Wall time of the whole fit [s].
        grounded: Whether a foot was filled in down to the support.
        unseen: Far ends of the unseen space held (``unseen_space``), -1 when no viewpoints
            were given (the unseen side is then only what the fit's size prior gives it).
    """

    envelopes: tuple[Superquadric, ...]
    union: UnionFit
    points: int
    fitted_points: int
    coverage: float
    fit_s: float
    grounded: bool
    unseen: int = -1

    def summary(self) -> dict:
        """The provenance entry: parts, points, coverage and time."""
        return {
            "parts": len(self.envelopes),
            "points": self.points,
            "fitted_points": self.fitted_points,
            "coverage": round(self.coverage, 6),
            "fit_ms": round(1e3 * self.fit_s, 1),
            "grounded": self.grounded,
            "unseen_ends": self.unseen,
        }


def fit_cloud(
    points: np.ndarray,
    max_parts: int = 4,
    seed: int = 0,
    viewpoints: np.ndarray | Sequence[Viewpoint] | None = None,
    fit_points: int = FIT_POINTS,
    support_z: float | None = None,
    restarts: int = 1,
) -> CloudEnvelope:
    """Envelopes of the object cloud ``points`` (N, 3) [m] (module doc); ``support_z`` [m] is the
    height of the surface it may rest on (None: none), ``viewpoints`` the cameras' positions
    (V, 3) [m], as in ``fit_superquadric``, or ``Viewpoint``s with their image bounds (the
    unseen space is then carved only where an image shows it), ``restarts`` as in ``fit_union``."""
    t0 = time.perf_counter()
    pts = np.asarray(points, dtype=float)
    rng = np.random.default_rng(seed)
    sample = pts if len(pts) <= fit_points else pts[rng.choice(len(pts), fit_points, replace=False)]
    grounded_sample = sample if support_z is None else grounded(sample, support_z)
    foot = grounded_sample[len(sample) :]
    union = fit_union(grounded_sample, max_parts, seed, viewpoints=positions(viewpoints), restarts=restarts)
    dense = pts[~sparse_outliers(pts)]
    envelopes = _holding(union, np.vstack([dense, foot]))
    hidden = np.zeros((0, 3))
    if viewpoints is not None:
        seen = sample[~sparse_outliers(sample)]  # rays and z-buffers from the subsample: the cost
        hidden, source = unseen_ends(seen, viewpoints, support_z, seed=seed)
        envelopes = _with_unseen_space(union, envelopes, seen, foot, hidden, source, dense)
        envelopes = _one_if_smaller(union, envelopes, np.vstack([dense, foot, hidden]))
    inside = inside_union(envelopes, dense)
    return CloudEnvelope(
        tuple(envelopes),
        union,
        len(pts),
        len(grounded_sample),
        float(inside.mean()) if len(dense) else 1.0,
        time.perf_counter() - t0,
        len(foot) > 0,
        len(hidden) if viewpoints is not None else -1,
    )


def fit_clouds(
    clouds: list[np.ndarray],
    max_parts: int = 4,
    seed: int = 0,
    viewpoints: np.ndarray | Sequence[Viewpoint] | None = None,
    fit_points: int = FIT_POINTS,
    support_z: float | None = None,
    workers: int = 1,
    restarts: int = 1,
) -> list[CloudEnvelope]:
    """``fit_cloud`` of every cloud of a map, in order; with ``workers`` > 1, in that many
    forked processes (they inherit the compiled kernels, so a worker starts in milliseconds),
    largest clouds first. Where the platform cannot fork, one after the other."""
    args = (max_parts, seed, viewpoints, fit_points, support_z, restarts)
    workers = min(workers, len(clouds))
    if workers <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        return [fit_cloud(c, *args) for c in clouds]
    order = sorted(range(len(clouds)), key=lambda k: -len(clouds[k]))
    with worker_pool(workers, mp_context=multiprocessing.get_context("fork")) as pool:
        futures = {k: pool.submit(fit_cloud, clouds[k], *args) for k in order}
        return [futures[k].result() for k in range(len(clouds))]


def _holding(
    union: UnionFit, points: np.ndarray, envelopes: list[Superquadric] | None = None
) -> list[Superquadric]:
    """The union's envelopes (or ``envelopes``, one per part), each grown to hold the ``points``
    (M, 3) outside all of them whose nearest fitted surface is its part's."""
    envelopes = list(union.envelopes if envelopes is None else envelopes)
    outside = points[~inside_union(envelopes, points)]
    if len(outside) == 0:
        return envelopes
    distances = np.stack([np.abs(part.distances(outside)) for part in union.parts], axis=1)
    nearest = np.argmin(distances, axis=1)
    for k, env in enumerate(envelopes):
        mine = outside[nearest == k]
        if len(mine):
            envelopes[k] = grown_to_contain(env, mine, np.maximum(distances[nearest == k, k], 1e-4))
    return envelopes


def _with_unseen_space(
    union: UnionFit,
    envelopes: list[Superquadric],
    dense: np.ndarray,
    foot: np.ndarray,
    hidden: np.ndarray,
    source: np.ndarray,
    everything: np.ndarray,
) -> list[Superquadric]:
    """The envelopes grown over the unseen space: every point of ``dense`` (the rays' points)
    goes to the part whose fitted surface passes nearest, every far end ``hidden`` (M, 3) to the
    part of its seen point ``dense[source]``; a part with far ends becomes the smallest of a few
    superquadrics that hold the convex hull of its points, foot and far ends, grown by
    EDGE_SPACINGS point spacings (``hull_enclosure``; the spacing of all of ``dense`` for a part
    that only one of them is nearest to). Last, every point of ``everything`` (the whole cloud's
    dense points), the foot and the far ends is held as in ``_holding``."""
    nearest = np.argmin(np.stack([np.abs(part.distances(dense)) for part in union.parts], axis=1), axis=1)
    foot_part = np.argmin(np.stack([np.abs(p.distances(foot)) for p in union.parts], axis=1), axis=1)
    grown = list(envelopes)
    for k in range(len(envelopes)):
        ends = hidden[nearest[source] == k]
        if len(ends) == 0:
            continue
        points = dense[nearest == k]
        cloud = np.vstack([points, foot[foot_part == k], ends])
        spacing = float(np.median(nearest_neighbours(points if len(points) > 1 else dense, 1)[0]))
        enclosure = enclosing_grown_hull(cloud, union.parts[k].fitted, EDGE_SPACINGS * spacing)
        if enclosure is not None:  # flat or too few points: the growth below still holds them
            grown[k] = enclosure
    return _holding(union, np.vstack([everything, foot, hidden]), grown)


def _one_if_smaller(union: UnionFit, envelopes: list[Superquadric], held: np.ndarray) -> list[Superquadric]:
    """``envelopes``, or one superquadric for the whole object where it takes less volume than
    their sum: the enclosure of the convex hull of every point ``held`` (M, 3) (the dense cloud,
    the foot and the far ends of the unseen space), grown by EDGE_SPACINGS point spacings. Seen
    from one side, a convex object can be split by its misfits (a rim, the noise of a partial
    view), and the unseen space behind every part then makes each part as deep as the object:
    one envelope holds it in less."""
    if len(envelopes) < 2:
        return envelopes
    spacing = float(np.median(nearest_neighbours(held, 1)[0]))
    largest = max(union.parts, key=lambda part: part.inliers.sum())
    one = enclosing_grown_hull(held, largest.fitted, EDGE_SPACINGS * spacing)
    if one is None or one.volume() >= sum(e.volume() for e in envelopes):
        return envelopes
    return [one]


def grounded(
    points: np.ndarray, z_support: float = 0.0, max_gap: float = 0.03, layer: float = 0.01, copies: int = 4
) -> np.ndarray:
    """``points`` (N, 3) [m] of an object standing on a support at height ``z_support``, with its
    unseen foot filled in: a segmenter cuts the points just above the support (the table's
    own noise), so when the lowest point is at most ``max_gap`` above it, the bottom ``layer``
    of points is copied down to the support in ``copies`` steps. An object that floats higher
    (or reaches below the support) is left as it is."""
    pts = np.asarray(points, dtype=float)
    z0 = float(pts[:, 2].min())
    gap = z0 - z_support
    if not (0.0 < gap <= max_gap):
        return pts
    foot = pts[pts[:, 2] < z0 + layer]
    fills = []
    for t in np.arange(copies) / copies:
        f = foot.copy()
        f[:, 2] = z_support + t * gap
        fills.append(f)
    return np.vstack([pts, *fills])
