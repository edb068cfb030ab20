"""Unions of superquadrics for non-convex clouds (a laptop's base and screen, an L bracket).

Recursive splitting by fit quality: isolated outliers are dropped once, one superquadric is
fitted; while fewer than ``max_parts`` parts exist, the part with the largest envelope is split
in two: among seeded k-means, its dominant RANSAC plane (inliers vs rest) and planar cuts
across the world and principal axes, the split whose halves have the smallest summed
bounding-box volume is fitted, and kept if its two envelopes together take at least
``min_gain`` less volume than the parent's (a rejected part is final). The number of parts
is thereby chosen by the data, bounded by ``max_parts``. Each part keeps the conservative envelope of
``fit_superquadric``, so the union contains every inlier of every part.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.cluster.vq import kmeans2

from semsafe.exceptions import InvalidInputError
from semsafe.geometry.superquadric import Superquadric
from semsafe.geometry.superquadric_fit import (
    SuperquadricFit,
    fit_superquadric,
    principal_frame,
)


@dataclass(frozen=True)
class UnionFit:
    """Parts of a union fit and the cloud split behind them.

    Attributes:
        parts: One fit per part.
        labels: Part index of every input point (N,), -1 for outliers (isolated, or rejected
            by their part's inlier rule, see ``superquadric_fit``).
    """

    parts: tuple[SuperquadricFit, ...]
    labels: np.ndarray

    @property
    def envelopes(self) -> list[Superquadric]:
        """The conservative envelope of every part."""
        return [p.envelope for p in self.parts]

    def coverage(self, points: np.ndarray) -> float:
        """Fraction of ``points`` (N, 3) inside at least one envelope."""
        inside = np.zeros(len(points), dtype=bool)
        for env in self.envelopes:
            inside |= env.gauge(points)[0] <= 1.0 + 1e-12
        return float(inside.mean()) if len(points) else 1.0

    @property
    def volume_overhead(self) -> float:
        """Sum of envelope volumes / sum of fitted volumes - 1."""
        return sum(p.envelope.volume() for p in self.parts) / sum(p.fitted.volume() for p in self.parts) - 1.0


def fit_union(
    points: np.ndarray,
    max_parts: int = 4,
    seed: int = 0,
    min_gain: float = 0.2,
    min_points: int = 30,
    measured: bool = True,
) -> UnionFit:
    """Fit a union of at most ``max_parts`` superquadrics to ``points`` (N, 3) [m];
    ``measured`` as in ``fit_superquadric``."""
    if not (isinstance(max_parts, int) and max_parts >= 1):
        raise InvalidInputError(f"max_parts must be a positive integer, got {max_parts!r}")
    pts = np.asarray(points, dtype=float)
    parts = [(np.arange(len(pts)), fit_superquadric(pts, seed, measured=measured))]
    done: list[tuple[np.ndarray, SuperquadricFit]] = []
    while parts and len(parts) + len(done) < max_parts:
        parts.sort(key=lambda part: part[1].envelope.volume())
        idx, fit = parts.pop()
        kept = idx[~fit.isolated]  # isolated points are dropped once, by the first fit
        candidates = [
            c
            for c in (
                _split_kmeans(pts, kept, seed, min_points),
                _split_plane(pts, kept, seed, min_points),
                *_split_cuts(pts, kept, min_points),
            )
            if c is not None
        ]
        if not candidates:
            done.append((idx, fit))
            continue
        children = min(candidates, key=lambda c: sum(_box_volume(pts[k]) for k in c))
        fits = [(c, _fit(pts, c, seed, measured)) for c in children]
        if _volume(fits) > (1.0 - min_gain) * fit.envelope.volume():
            done.append((idx, fit))
            continue
        parts.extend(fits)
    parts += done
    labels = np.full(len(pts), -1)
    for k, (idx, fit) in enumerate(parts):
        labels[idx[fit.inliers]] = k
    return UnionFit(tuple(f for _, f in parts), labels)


def _fit(points: np.ndarray, idx: np.ndarray, seed: int, measured: bool) -> SuperquadricFit:
    """Fit ``points[idx]``, already free of isolated outliers: a point at a cut between two parts
    may look isolated within its part, yet it belongs to the object and must stay covered."""
    return fit_superquadric(points[idx], seed, outliers=np.zeros(len(idx), dtype=bool), measured=measured)


def _volume(fits: list[tuple[np.ndarray, SuperquadricFit]]) -> float:
    return sum(f.envelope.volume() for _, f in fits)


def _box_volume(cloud: np.ndarray) -> float:
    """Volume of the principal-axes bounding box: the cheap proxy that ranks candidate splits."""
    centre, axes, _ = principal_frame(cloud)
    local = (cloud - centre) @ axes
    return float(np.prod(local.max(axis=0) - local.min(axis=0) + 1e-4))


def _split_cuts(points: np.ndarray, idx: np.ndarray, min_points: int) -> list[list[np.ndarray] | None]:
    """Planar cuts across the world and principal axes at the 15 ... 85 % quantiles."""
    if len(idx) < 2 * min_points:
        return []
    cloud = points[idx]
    axes = np.vstack([np.eye(3), principal_frame(cloud)[1].T])
    cuts = []
    for axis in axes:
        t = cloud @ axis
        for q in np.quantile(t, np.linspace(0.15, 0.85, 8)):
            cuts.append(_usable(points, [idx[t <= q], idx[t > q]], min_points))
    return cuts


def _usable(points: np.ndarray, children: list[np.ndarray], min_points: int) -> list[np.ndarray] | None:
    if min(len(c) for c in children) < min_points:
        return None
    if any(np.linalg.matrix_rank(points[c] - points[c].mean(axis=0), tol=1e-6) < 2 for c in children):
        return None
    return children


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
    best = np.zeros(len(idx), dtype=bool)
    for _ in range(trials):
        a, b, c = cloud[rng.choice(len(cloud), 3, replace=False)]
        n = np.cross(b - a, c - a)
        norm = np.linalg.norm(n)
        if norm < 1e-12:
            continue
        inliers = np.abs((cloud - a) @ (n / norm)) < tol
        if inliers.sum() > best.sum():
            best = inliers
    return _usable(points, [idx[best], idx[~best]], min_points)
