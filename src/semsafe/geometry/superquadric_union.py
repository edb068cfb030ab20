"""Unions of superquadrics for non-convex clouds (a laptop's base and screen, an L bracket).

Recursive splitting by fit quality: isolated outliers are dropped once, one superquadric is
fitted; while fewer than ``max_parts`` parts exist, the part with the largest envelope is split
in two, by seeded k-means on its points and by its dominant RANSAC plane (inliers vs rest),
and the better split is kept if its two envelopes together take at least ``min_gain`` less
volume than the parent's (a rejected part is final). The number of parts is thereby chosen by
the data, bounded by ``max_parts``. Each part keeps the conservative envelope of
``fit_superquadric``, so the union contains every inlier of every part.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.cluster.vq import kmeans2

from semsafe.exceptions import InvalidInputError
from semsafe.geometry.superquadric import Superquadric
from semsafe.geometry.superquadric_fit import SuperquadricFit, fit_superquadric, sparse_outliers


@dataclass(frozen=True)
class UnionFit:
    """Parts of a union fit and the cloud split behind them.

    Attributes:
        parts: One fit per part.
        labels: Part index of every input point (N,), -1 for isolated outliers.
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
    points: np.ndarray, max_parts: int = 4, seed: int = 0, min_gain: float = 0.2, min_points: int = 30
) -> UnionFit:
    """Fit a union of at most ``max_parts`` superquadrics to ``points`` (N, 3) [m]."""
    if not (isinstance(max_parts, int) and max_parts >= 1):
        raise InvalidInputError(f"max_parts must be a positive integer, got {max_parts!r}")
    pts = np.asarray(points, dtype=float)
    dense = np.flatnonzero(~sparse_outliers(pts))
    parts = [(dense, fit_superquadric(pts[dense], seed))]
    done: list[tuple[np.ndarray, SuperquadricFit]] = []
    while parts and len(parts) + len(done) < max_parts:
        parts.sort(key=lambda part: part[1].envelope.volume())
        idx, fit = parts.pop()
        best: list[tuple[np.ndarray, SuperquadricFit]] = []
        for children in (_split_kmeans(pts, idx, seed, min_points), _split_plane(pts, idx, seed, min_points)):
            if children is None:
                continue
            fits = [(c, fit_superquadric(pts[c], seed)) for c in children]
            if not best or _volume(fits) < _volume(best):
                best = fits
        if not best or _volume(best) > (1.0 - min_gain) * fit.envelope.volume():
            done.append((idx, fit))
            continue
        parts.extend(best)
    parts += done
    labels = np.full(len(pts), -1)
    for k, (idx, _) in enumerate(parts):
        labels[idx] = k
    return UnionFit(tuple(f for _, f in parts), labels)


def _volume(fits: list[tuple[np.ndarray, SuperquadricFit]]) -> float:
    return sum(f.envelope.volume() for _, f in fits)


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
