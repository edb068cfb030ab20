"""Unions of superquadrics for non-convex clouds (a laptop's base and screen, a cat's legs).

Hierarchical splitting, as hierarchical EMS does it, guided by the fit's own misfit: one
superquadric is fitted (isolated outliers are dropped once, by this first fit); while fewer
than ``max_parts`` parts exist, the part that fits its points worst (largest inlier RMS
residual) is tried in two or more, unless its RMS residual is within NOISE_RATIO of the
cloud's own noise (``surface_noise``: no split fits better than the sensor measures; single
shapes read 1.0-1.5, a laptop or an L bracket fitted whole 1.6-6).

Candidate splits: seeded k-means, the dominant RANSAC plane (inliers vs rest), the best
``CUT_CANDIDATES`` planar cuts across the world and principal axes (ranked by the summed
bounding-box volume of the halves), and EMS's own split (``_split_misfits``): the core one
superquadric explains, found by trimming, and the connected clusters of the points it does
not (legs, a head, a tail). Every part of every candidate is fitted, given one round of
nearest-surface reassignment (``_reassigned``) and refitted. A candidate is scored by the RMS
distance of the part's points to the boundary of the union of its parts' surfaces
(``union_distances``: a point buried inside another part is as far from the union as it lies
deep, so parts that swallow each other's points do not score as well as they fit their
own). Among candidates whose envelopes take at most MAX_GROWTH more volume than the parent's,
the smallest score wins, or, among those within its relative standard error 1 / sqrt(2 n) of
it (n points: a difference the noise can make), the smallest summed envelope volume; a split
into plates only wins over one with a solid part when its score is within the single fit's
TIE_TOLERANCE (``_best_split``). It is kept when its misfit, sqrt(rms^2 - noise^2), is below
``split_ratio`` times the parent's, measured the same way; otherwise the part is final. The
number of parts is thereby chosen by the data, bounded by ``max_parts``.

Then parts that do not pay for themselves are merged away (``_without_redundant``: without
them the cloud lies as near the union, within the standard error), two rounds of
reassignment let the parts run on to their true ends where they meet, and every part of a
split cloud is refitted on its points plus the other parts' points that lie on its surface
run on (``_shared``: the arms of an L bracket through its corner, a laptop's screen down to
its base), on a subsample of FINAL_FIT_POINTS instead of 300 (a part's extent is set by the
few points on its narrow faces), where that keeps the cloud as near the union
(``_run_on_where_it_fits``: a cat's leg run on into its body would bury the body). A part
refitted after reassignment is refined from its previous fit (``fit_superquadric``'s
``start``) instead of searched from scratch. Last, a part's envelope is the smaller of the
conservative envelope of ``fit_superquadric`` and the enclosure of its inliers' convex hull
grown by the point spacing (``_hull_bounded``), which keeps the union near the cloud's hull.
(The figures behind these choices: ``docs/benchmarks/superquadric_fit.md`` and
``benchmarks/superquadric_fit.py --tables union``.)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.cluster.vq import kmeans2
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull, cKDTree

from semsafe.compiled import kernel
from semsafe.exceptions import InvalidInputError
from semsafe.geometry.fitting.cloud_neighbours import CloudNeighbours
from semsafe.geometry.fitting.cloud_units import CloudUnits
from semsafe.geometry.fitting.hull_enclosure import enclosing_grown_hull
from semsafe.geometry.fitting.plane_hypotheses import best_supported_plane
from semsafe.geometry.fitting.single_fit import (
    BAND_SIGMAS,
    MAX_FIT_POINTS,
    MIN_THICKNESS,
    NEIGHBOURS,
    TIE_TOLERANCE,
    SuperquadricFit,
    checked_points,
    fit_in_units,
    grown_to_contain,
    principal_frame,
    sparse_outliers,
    validate_viewpoints,
)
from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.geometry.shapes.support_function import bounds

Part = tuple[np.ndarray, SuperquadricFit]
"""A part of a union being fitted: the indices of its points in the cloud, and their fit."""
CUT_CANDIDATES = 2
REASSIGN_ROUNDS = 2
FINAL_FIT_POINTS = 1000
NOISE_RATIO = 1.5
SHARED_SIGMAS = 2.0
RUN_ON_RATIO = 0.5
SPLIT_RATIO = 0.95
MAX_GROWTH = 0.2
CORE_ROUNDS = 2
CORE_QUANTILE = 0.6
LINK_SPACINGS = 2.5
NOISE_NEIGHBOURS = 16
"""Points of a patch in ``surface_noise`` (each point and its 15 nearest others)."""


@dataclass(frozen=True)
class UnionFit:
    """Parts of a union fit and the cloud split behind them.

    Attributes:
        parts: One fit per part.
        labels: Part index of every input point (N,), -1 for outliers (isolated, or rejected
            by their part's inlier rule, see ``fitting.single_fit``); a point at a seam, an
            inlier of two parts, gets the later one.
    """

    parts: tuple[SuperquadricFit, ...]
    labels: np.ndarray

    @property
    def envelopes(self) -> list[Superquadric]:
        """The conservative envelope of every part."""
        return [p.envelope for p in self.parts]

    def coverage(self, points: np.ndarray) -> float:
        """Fraction of ``points`` (N, 3) inside at least one envelope."""
        return float(inside_union(self.envelopes, points, 1e-12).mean()) if len(points) else 1.0

    @property
    def volume_overhead(self) -> float:
        """Sum of envelope volumes / sum of fitted volumes - 1."""
        return sum(p.envelope.volume() for p in self.parts) / sum(p.fitted.volume() for p in self.parts) - 1.0


def inside_union(envelopes: Sequence[Superquadric], points: np.ndarray, tolerance: float = 0.0) -> np.ndarray:
    """Mask (N,) of the ``points`` (N, 3) inside at least one of ``envelopes``: gauge <= 1 +
    ``tolerance``."""
    inside = np.zeros(len(points), dtype=bool)
    for env in envelopes:
        inside |= env.gauge(points)[0] <= 1.0 + tolerance
    return inside


def outside_hull_fraction(
    envelopes: Sequence[Superquadric],
    cloud: np.ndarray,
    margin: float,
    rng: np.random.Generator,
    samples: int = 200_000,
) -> float:
    """Fraction of the volume of the union of ``envelopes`` outside the convex hull of ``cloud``
    (N, 3) grown by ``margin`` [m]: Monte Carlo, ``samples`` uniform in the union's bounding box
    (the measure of ``benchmarks/superquadric_fit.py``'s union table)."""
    lo, hi = bounds(list(envelopes))
    inside = rng.uniform(lo, hi, (samples, 3))
    inside = inside[inside_union(envelopes, inside)]
    hull = ConvexHull(cloud)
    outside = np.any(inside @ hull.equations[:, :3].T + hull.equations[:, 3] > margin, axis=1)
    return float(outside.mean()) if len(inside) else 0.0


def union_distances(points: np.ndarray, fits: Sequence[SuperquadricFit]) -> np.ndarray:
    """Distances (N,) [m] of ``points`` (N, 3) to the boundary of the union of the ``fits``'
    surfaces, from each fit's residual d_k (``distances``, negative inside): a point outside
    every part is min_k |d_k| from the boundary; one inside some parts must leave each of
    them, so it is max_k -d_k (the deepest) from it (a point of a cat's leg buried in the
    superquadric of its body is as far from the union's surface as it lies deep in the body)."""
    d = np.stack([f.distances(points) for f in fits], axis=1)
    depth = np.max(-d, axis=1)
    return np.where(depth > 0.0, depth, np.min(np.abs(d), axis=1))


def fit_union(
    points: np.ndarray,
    max_parts: int = 4,
    seed: int = 0,
    max_growth: float = MAX_GROWTH,
    min_points: int = 30,
    measured: bool = True,
    split_ratio: float = SPLIT_RATIO,
    viewpoints: np.ndarray | None = None,
    restarts: int = 1,
) -> UnionFit:
    """Fit a union of at most ``max_parts`` superquadrics to ``points`` (N, 3), in the fit's own
    units (``cloud_units``: scale-free), in the points' units; ``measured`` and ``viewpoints``
    as in ``fit_superquadric``. With ``restarts`` k > 1, the union is fitted from seeds
    ``seed`` ... ``seed + k - 1`` (k times the time) and the one the cloud's points that are not
    isolated lie nearest (RMS of ``union_distances``) is kept: the splits' k-means and RANSAC
    draws decide which parts are found, and on EMS's animals one seed's mean distance is up to
    1.5x another's."""
    if not (isinstance(max_parts, int) and max_parts >= 1):
        raise InvalidInputError(f"max_parts must be a positive integer, got {max_parts!r}")
    if not (isinstance(restarts, int) and restarts >= 1):
        raise InvalidInputError(f"restarts must be a positive integer, got {restarts!r}")
    pts = checked_points(points)
    views = validate_viewpoints(viewpoints)
    units = CloudUnits.of(pts)
    fit_pts, fit_views = units.to_fit(pts), units.to_fit(views)
    unions = [
        _fit_union_in_units(fit_pts, max_parts, s, max_growth, min_points, measured, split_ratio, fit_views)
        for s in range(seed, seed + restarts)
    ]
    union = unions[0]
    if restarts > 1:
        dense = fit_pts[~sparse_outliers(fit_pts)]
        union = min(unions, key=lambda u: float(np.mean(union_distances(dense, u.parts) ** 2)))
    return UnionFit(tuple(units.fit_to_cloud(part) for part in union.parts), union.labels)


def _fit_union_in_units(
    pts: np.ndarray,
    max_parts: int,
    seed: int,
    max_growth: float,
    min_points: int,
    measured: bool,
    split_ratio: float,
    viewpoints: np.ndarray,
) -> UnionFit:
    """``fit_union`` of checked points already in the fit's units."""
    if max_parts == 1:
        return _single(pts, seed, measured, viewpoints)
    cloud = CloudNeighbours(pts)
    everything = np.arange(len(pts))
    first = fit_in_units(
        pts,
        seed,
        MAX_FIT_POINTS,
        MIN_THICKNESS,
        None,
        measured,
        viewpoints,
        None,
        cloud.within(everything, NEIGHBOURS),
    )
    parts = [(everything, first)]

    def fit_part(
        idx: np.ndarray, max_fit_points: int = MAX_FIT_POINTS, start: SuperquadricFit | None = None
    ) -> SuperquadricFit:
        """Fit ``pts[idx]``, already free of isolated outliers: a point at a cut between two
        parts may look isolated within its part, yet it belongs to the object and must stay
        covered. ``max_fit_points`` and ``start`` as in ``fit_superquadric``."""
        no_outliers = np.zeros(len(idx), dtype=bool)
        return fit_in_units(
            pts[idx],
            seed,
            max_fit_points,
            MIN_THICKNESS,
            no_outliers,
            measured,
            viewpoints,
            start,
            cloud.within(idx, NEIGHBOURS),
        )

    done: list[tuple[np.ndarray, SuperquadricFit]] = []
    dense = everything[~first.isolated]
    noise = surface_noise(pts[dense], neighbours=cloud.within(dense, NOISE_NEIGHBOURS - 1)[1])

    def misfit(rms: float) -> float:
        """The part of an RMS residual [m] that the sensor noise does not explain."""
        return float(np.sqrt(max(rms**2 - noise**2, 0.0)))

    while parts and len(parts) + len(done) < max_parts:
        parts.sort(key=lambda part: part[1].rms)
        idx, fit = parts.pop()
        if fit.rms <= NOISE_RATIO * noise:  # the part follows its points to within the sensor noise
            done.append((idx, fit))
            continue
        kept = idx[~fit.isolated]  # isolated points are dropped once, by the first fit
        cuts = sorted(
            (c for c in _split_cuts(pts, kept, min_points) if c is not None),
            key=lambda c: sum(_box_volume(pts[k]) for k in c),
        )
        budget = max_parts - len(parts) - len(done)
        candidates = [
            c
            for c in (
                _split_kmeans(pts, kept, seed, min_points),
                _split_plane(pts, kept, seed, min_points),
                _split_misfits(pts, kept, fit, fit_part, cloud, noise, min_points, budget),
            )
            if c is not None
        ] + cuts[:CUT_CANDIDATES]
        fitted = [
            _reassigned(pts, [(c, fit_part(c)) for c in children], fit_part, min_points)
            for children in candidates
        ]
        eligible = [f for f in fitted if _volume(f) <= (1.0 + max_growth) * fit.envelope.volume()]
        rms, best = _best_split(pts[kept], eligible)
        if best is None or misfit(rms) > split_ratio * misfit(_union_rms(pts[kept], [(kept, fit)])):
            done.append((idx, fit))
            continue
        parts.extend(best)
    parts = _without_redundant(pts, parts + done, fit_part)
    for _ in range(REASSIGN_ROUNDS):
        parts = _reassigned(pts, parts, fit_part, min_points)
    if len(parts) > 1:
        parts = _run_on_where_it_fits(pts, parts, _shared(pts, parts, cloud), fit_part)
        spacing = float(np.median(cloud.within(dense, 1)[0]))
        parts = [
            (idx, _hull_bounded(pts[np.union1d(idx[fit.inliers], np.setdiff1d(seam, idx))], fit, spacing))
            for (idx, fit), seam in zip(parts, _shared(pts, parts, cloud, doubled=False), strict=True)
        ]
    labels = np.full(len(pts), -1)
    for k, (idx, fit) in enumerate(parts):
        labels[idx[fit.inliers]] = k
    return UnionFit(tuple(f for _, f in parts), labels)


def load_kernels() -> None:
    """Compile, or load from numba's cache, the fit's kernels, by fitting two small clouds (a
    blob and a plate) and ranking a cut of the blob: a fresh process otherwise spends about
    0.3 s loading them inside its first fit (and seconds compiling them when numba's cache is
    empty), which callers that time their fits (``semsafe fit``, the benchmark) do not want
    counted."""
    blob = np.random.default_rng(0).normal(size=(100, 3))
    for cloud in (blob, blob * [1.0, 1.0, 0.05]):
        fit_union(cloud, 1)
    _box_volume(blob)
    _collinear(blob)


def _single(pts: np.ndarray, seed: int, measured: bool, viewpoints: np.ndarray | None) -> UnionFit:
    """A union of one part: the single fit."""
    fit = fit_in_units(pts, seed, MAX_FIT_POINTS, MIN_THICKNESS, None, measured, viewpoints, None, None)
    labels = np.where(fit.inliers, 0, -1)
    return UnionFit((fit,), labels)


def surface_noise(
    points: np.ndarray, k: int = NOISE_NEIGHBOURS, neighbours: np.ndarray | None = None
) -> float:
    """The sensor noise [m] as the cloud shows it, whatever shape it lies on: the median over
    the points (N, 3) of sqrt(lambda_min), the smallest eigenvalue of the covariance of each
    point and its k - 1 nearest neighbours (the spread across a local plane; curvature adds
    little, and at 5 mm noise the patches are only a few noise widths across). A
    plate that the neighbourhoods span (a 1 cm screen seen from both sides) reads as its half
    thickness. ``neighbours`` (N, k - 1): each point's k - 1 nearest others, when known."""
    if len(points) < k:
        return 0.0
    if neighbours is None:
        _, idx = cKDTree(points).query(points, k)
    else:  # each point's k - 1 nearest others, as ``CloudNeighbours.within`` gives them
        idx = np.hstack([np.arange(len(points))[:, None], neighbours])
    patch = points[idx] - points[idx].mean(axis=1, keepdims=True)
    smallest = np.linalg.eigvalsh(np.einsum("nki,nkj->nij", patch, patch) / k)[:, 0]
    return float(np.sqrt(max(np.median(smallest), 0.0)))


def _reassigned(
    points: np.ndarray,
    parts: list[tuple[np.ndarray, SuperquadricFit]],
    fit_part: Callable[..., SuperquadricFit],
    min_points: int,
) -> list[tuple[np.ndarray, SuperquadricFit]]:
    """``parts`` refitted after every point of theirs goes to the part whose fitted surface
    passes nearest, by the residual each part's fit used (one round of a hard-assignment EM
    fit): a cut through the corner where two parts meet gives each part a piece of the other;
    reassigned, the parts run on to their true ends and overlap there. A part left with fewer
    than ``min_points`` keeps its old points, refitted with the ones it gained (the others
    have given them up: no point is left to no part)."""
    if len(parts) < 2:
        return parts
    members = np.unique(np.concatenate([idx[~fit.isolated] for idx, fit in parts]))
    distance = np.stack([np.abs(fit.distances(points[members])) for _, fit in parts], axis=1)
    nearest = np.argmin(distance, axis=1)
    refitted = []
    for k, (idx, fit) in enumerate(parts):
        own = members[nearest == k]
        if len(own) < min_points:
            own = np.union1d(own, idx[~fit.isolated])
        if not np.array_equal(own, np.sort(idx[~fit.isolated])):
            refitted.append((own, fit_part(own, start=fit)))
        else:
            refitted.append((idx, fit))
    return refitted


def _shared(
    points: np.ndarray, parts: list[Part], cloud: CloudNeighbours, doubled: bool = True
) -> list[np.ndarray]:
    """Every part's point indices, with the points of the others that lie on its surface run
    on (``_run_on``; ``doubled`` False: every scale grown by the point spacing only, the seam
    where its last points stop), within SHARED_SIGMAS of its noise. Where two parts meet, the faces there
    lie on both: the corner block of an L bracket belongs to either arm, and reassignment gives
    it to one, so the other arm stops at the seam and the block's unseen bottom is left to the
    first arm's end, which only the last points seen on its sides bound. Refitted with the
    shared points, each arm runs on to its true end, and a laptop's screen down to the base."""
    members = np.unique(np.concatenate([idx for idx, _ in parts]))
    spacing = float(np.median(cloud.within(members, 1)[0][:, 0]))
    shared = []
    for idx, fit in parts:
        sq = fit.fitted
        grown = (
            _run_on(sq, spacing)
            if doubled
            else Superquadric(sq.center, sq.rotation, sq.scale + spacing, sq.epsilon)
        )
        run_on = replace(fit, fitted=grown)
        near = members[np.abs(run_on.distances(points[members])) <= SHARED_SIGMAS * fit.sigma]
        shared.append(np.union1d(idx, near))
    return shared


def _without_redundant(
    points: np.ndarray, parts: list[Part], fit_part: Callable[..., SuperquadricFit]
) -> list[Part]:
    """``parts`` without those that do not pay for themselves, smallest first: a part whose
    removal keeps the RMS distance of the cloud to the union within its relative standard
    error 1 / sqrt(2 N) of what it was (its points lie on the others' surfaces, or inside
    them) is dropped, and each of its points goes to the part whose surface passes nearest,
    refitted with them (its envelope then holds them)."""
    members = points[np.unique(np.concatenate([idx for idx, _ in parts]))]
    for idx in sorted((idx for idx, _ in parts), key=len):
        if len(parts) == 1:
            break
        rest = [part for part in parts if part[0] is not idx]
        if not _as_near(members, rest, parts):
            continue
        nearest = np.argmin(np.stack([np.abs(f.distances(points[idx])) for _, f in rest], axis=1), axis=1)
        parts = [
            (own, fit)
            if not (nearest == j).any()
            else (mine := np.union1d(own, idx[nearest == j]), fit_part(mine, start=fit))
            for j, (own, fit) in enumerate(rest)
        ]
    return parts


def _run_on_where_it_fits(
    points: np.ndarray,
    parts: list[Part],
    shared: list[np.ndarray],
    fit_part: Callable[..., SuperquadricFit],
) -> list[Part]:
    """``parts``, each refitted on its points and those of the others it runs on to
    (``shared``, from ``_shared``; on FINAL_FIT_POINTS): the refit replaces the part where it
    keeps the RMS distance of the cloud to the union within its relative standard error
    1 / sqrt(2 N) of what it was (an arm runs on through the corner block of an L bracket
    without changing the union's surface); where it does not (a cat's leg run on into its body
    would bury the body's points), the part is refitted on its own points, on as many."""
    members = points[np.unique(np.concatenate([idx for idx, _ in parts]))]
    for k, (idx, fit) in enumerate(list(parts)):
        run_on = fit_part(shared[k], max_fit_points=FINAL_FIT_POINTS, start=fit)
        trial = [*parts[:k], (shared[k], run_on), *parts[k + 1 :]]
        if _as_near(members, trial, parts):
            parts = trial
        else:  # refitted on its own points, on as many as the run-on refit
            parts = [
                *parts[:k],
                (idx, fit_part(idx, max_fit_points=FINAL_FIT_POINTS, start=fit)),
                *parts[k + 1 :],
            ]
    return parts


def _hull_bounded(points: np.ndarray, fit: SuperquadricFit, spacing: float) -> SuperquadricFit:
    """``fit`` of a union's part with an envelope that holds ``points`` (N, 3) (its inliers and
    the others' points at its seams, where its own last points stop up to a spacing short of
    the part it meets): the smaller of its envelope grown to hold them and the smallest
    candidate superquadric that holds their convex hull grown by the cloud's point ``spacing``
    [m] (``hull_enclosure.enclosing_grown_hull``). A part whose surface does not follow its
    points (a cat's head as one superquadric) grows its envelope on every side to hold the
    worst of them, out of the cloud's hull, while the enclosure of their hull stays near it."""
    outside = points[fit.envelope.gauge(points)[0] > 1.0]
    envelope = fit.envelope
    if len(outside):
        envelope = grown_to_contain(envelope, outside, np.full(len(outside), spacing))
    enclosure = enclosing_grown_hull(points, fit.fitted, spacing)
    if enclosure is not None and enclosure.volume() < envelope.volume():
        envelope = enclosure
    if envelope is fit.envelope:
        return fit
    return replace(
        fit, envelope=envelope, coverage=1.0, volume_overhead=envelope.volume() / fit.fitted.volume() - 1.0
    )


def _run_on(sq: Superquadric, spacing: float) -> Superquadric:
    """``sq`` run on along its longest axis (that scale doubled: an arm through the corner
    block it shares with another), and by ``spacing`` [m], the cloud's point spacing, along
    every other axis at least RUN_ON_RATIO as long (a plate's other in-plane axis). A part that
    meets another at its end, a screen on a laptop's base, has its last points within about a
    spacing of the seam (the nearer ones went to the other part): run on by a spacing, its
    envelope reaches the base; doubled, the screen ran on through the base and out below it."""
    longest = np.argmax(sq.scale)
    scale = np.where(sq.scale >= RUN_ON_RATIO * sq.scale[longest], sq.scale + spacing, sq.scale)
    scale[longest] = 2.0 * sq.scale[longest]
    return Superquadric(sq.center, sq.rotation, scale, sq.epsilon)


def _volume(fits: list[tuple[np.ndarray, SuperquadricFit]]) -> float:
    return sum(f.envelope.volume() for _, f in fits)


def _union_rms(points: np.ndarray, parts: list[Part]) -> float:
    """RMS [m] over ``points`` (N, 3) of their distance to the union of the ``parts``' surfaces
    (``union_distances``)."""
    return float(np.sqrt(np.mean(union_distances(points, [f for _, f in parts]) ** 2)))


def _as_near(points: np.ndarray, trial: list[Part], parts: list[Part]) -> bool:
    """Whether ``points`` (N, 3) lie as near the union of ``trial`` as of ``parts``: its RMS
    distance (``_union_rms``) within the RMS's relative standard error 1 / sqrt(2 N) of theirs,
    a difference the noise can make."""
    return _union_rms(points, trial) <= (1.0 + 1.0 / np.sqrt(2.0 * len(points))) * _union_rms(points, parts)


def _best_split(
    points: np.ndarray, splits: list[list[tuple[np.ndarray, SuperquadricFit]]]
) -> tuple[float, list[tuple[np.ndarray, SuperquadricFit]] | None]:
    """(union RMS [m], split) of the candidate ``splits`` of a part's ``points`` (N, 3) with the
    smallest RMS distance of those points to the union of the split's surfaces
    (``union_distances``: a part buried in another does not fit the points there, however
    well it fits its own), or of the smallest envelope volume among those within the RMS's
    own relative standard error, 1 / sqrt(2 N), of it (a difference the noise can make: then
    the smallest union consistent with the points wins, as the size prior settles a single
    fit); (inf, None) without candidates. A split into plates only (a laptop's base and
    screen) within TIE_TOLERANCE of that RMS, the single fit's own tolerance for a near-tie,
    wins over one with a solid part: seen from one side at 5 mm noise, a screen fitted as a
    blob follows the noise a little better (RMS 3-7 % lower) with an envelope four times as
    large, and the plate fits the data as well as the fit can tell."""
    if not splits:
        return np.inf, None
    rms = [_union_rms(points, f) for f in splits]
    near = [k for k, r in enumerate(rms) if r <= (1.0 + 1.0 / np.sqrt(2.0 * len(points))) * min(rms)]
    best = min(near, key=lambda k: _volume(splits[k]))
    plates = [
        k
        for k, r in enumerate(rms)
        if all(f.plate for _, f in splits[k]) and r <= (1.0 + TIE_TOLERANCE) * min(rms)
    ]
    if plates and not all(f.plate for _, f in splits[best]):
        best = min(plates, key=lambda k: _volume(splits[k]))
    return rms[best], splits[best]


@kernel
def _box_volume(cloud: np.ndarray) -> float:
    """Volume of the principal-axes box holding 1 ... 99 % of the points (N, 3) along each axis
    (a few stray points do not count): the cheap proxy that ranks candidate cuts (compiled:
    it runs on both halves of about 100 cuts per split)."""
    centred = cloud - np.sum(cloud, axis=0) / cloud.shape[0]
    axes = np.linalg.eigh(centred.T @ centred)[1]
    local = centred @ axes
    volume = 1.0
    for j in range(3):
        column = np.ascontiguousarray(local[:, j])
        volume *= np.percentile(column, 99.0) - np.percentile(column, 1.0) + 1e-4
    return volume


def _split_cuts(points: np.ndarray, idx: np.ndarray, min_points: int) -> list[list[np.ndarray] | None]:
    """Planar cuts across the world and principal axes at the 10, 15, ..., 90 % quantiles."""
    if len(idx) < 2 * min_points:
        return []
    cloud = points[idx]
    axes = np.vstack([np.eye(3), principal_frame(cloud)[1].T])
    cuts = []
    for axis in axes:
        t = cloud @ axis
        for q in np.quantile(t, np.linspace(0.1, 0.9, 17)):
            cuts.append(_usable(points, [idx[t <= q], idx[t > q]], min_points))
    return cuts


@kernel
def _collinear(cloud: np.ndarray) -> bool:
    """Whether the points (N, 3) lie on a line: the second singular value of the centred
    points, sqrt(lambda_2) of their scatter matrix, below 1e-6 m."""
    centred = cloud - np.sum(cloud, axis=0) / cloud.shape[0]
    return np.linalg.eigvalsh(centred.T @ centred)[1] < 1e-12


def _usable(points: np.ndarray, children: list[np.ndarray], min_points: int) -> list[np.ndarray] | None:
    if min(len(c) for c in children) < min_points:
        return None
    if any(_collinear(points[c]) for c in children):
        return None
    return children


def _split_misfits(
    points: np.ndarray,
    idx: np.ndarray,
    fit: SuperquadricFit,
    fit_part: Callable[..., SuperquadricFit],
    cloud: CloudNeighbours,
    noise: float,
    min_points: int,
    budget: int,
) -> list[np.ndarray] | None:
    """The split hierarchical EMS makes: a core that one superquadric explains, and the
    connected clusters of the points it does not (a cat's legs, head and tail off its body).
    The core is found by trimming: the fit is refitted CORE_ROUNDS times on the points within
    the CORE_QUANTILE of its residuals; the points more than BAND_SIGMAS core sigmas (at least
    the noise) off the core's surface are the misfits, joined into clusters by links shorter
    than LINK_SPACINGS point spacings. At most ``budget`` - 1 clusters of ``min_points`` or
    more become parts (the largest); the rest stay with the core."""
    if len(idx) < 2 * min_points or budget < 2:
        return None
    d = np.abs(fit.distances(points[idx]))
    for _ in range(CORE_ROUNDS):
        core = idx[d <= np.quantile(d, CORE_QUANTILE)]
        fit = fit_part(core, start=fit)
        d = np.abs(fit.distances(points[idx]))
    misfit = d > BAND_SIGMAS * max(fit.sigma, noise)
    if misfit.sum() < min_points:
        return None
    spacing = float(np.median(cloud.within(idx, 1)[0][:, 0]))
    off = idx[misfit]
    pairs = cKDTree(points[off]).query_pairs(LINK_SPACINGS * spacing, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(off), len(off)))
    _, label = connected_components(graph, directed=False)
    sizes = np.bincount(label)
    kept = [k for k in np.argsort(-sizes)[: budget - 1] if sizes[k] >= min_points]
    if not kept:
        return None
    clusters = [off[label == k] for k in kept]
    rest = np.setdiff1d(idx, np.concatenate(clusters))
    return _usable(points, [rest, *clusters], min_points)


def _split_kmeans(points: np.ndarray, idx: np.ndarray, seed: int, min_points: int) -> list[np.ndarray] | None:
    """Indices of two k-means clusters of ``points[idx]``, or None when one is too small or flat."""
    if len(idx) < 2 * min_points:
        return None
    _, label = kmeans2(points[idx], 2, seed=np.random.default_rng(seed), minit="++")
    return _usable(points, [idx[label == k] for k in (0, 1)], min_points)


def _split_plane(
    points: np.ndarray, idx: np.ndarray, seed: int, min_points: int, trials: int = 200
) -> list[np.ndarray] | None:
    """Indices of the dominant plane's inliers (RANSAC, tolerance 1 % of the cloud size) and the
    rest, or None. Separates a laptop's base from its screen, a shelf from its wall."""
    if len(idx) < 2 * min_points:
        return None
    cloud = points[idx]
    rng = np.random.default_rng(seed)
    tol = 0.01 * float(np.linalg.norm(cloud.max(axis=0) - cloud.min(axis=0)))
    a, b, c = np.moveaxis(
        cloud[np.array([rng.choice(len(cloud), 3, replace=False) for _ in range(trials)])], 1, 0
    )
    plane = best_supported_plane(cloud, a, b, c, tol)
    if plane is None:
        return None
    normal, anchor, _ = plane
    best = np.abs((cloud - anchor) @ normal) < tol  # the inliers as this split always measured them
    return _usable(points, [idx[best], idx[~best]], min_points)
