"""Covering spheres: k spheres whose union holds every sampled surface point of a link.

A link's collision mesh is sampled uniformly by area (``sample_mesh_surface``); the points are
split among k spheres by Lloyd-style iterations (each point to the nearest centre, each centre
to the middle of its points' bounding box), and each sphere's radius is the largest distance
to its points, so the union covers every sample. Of several seeded starts, the one with the
least total volume sum(r^3) is kept. ``coverage`` measures a sphere set on fresh samples.
"""

from __future__ import annotations

import numpy as np


def sample_mesh_surface(
    vertices: np.ndarray, faces: np.ndarray, count: int, rng: np.random.Generator
) -> np.ndarray:
    """``count`` points (N, 3) uniformly on the triangles ``faces`` (F, 3) of ``vertices`` (V, 3)."""
    a, b, c = vertices[faces[:, 0]], vertices[faces[:, 1]], vertices[faces[:, 2]]
    area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    k = rng.choice(len(faces), count, p=area / area.sum())
    s, t = np.sqrt(rng.random(count)), rng.random(count)
    return (1 - s)[:, None] * a[k] + (s * (1 - t))[:, None] * b[k] + (s * t)[:, None] * c[k]


def covering_spheres(
    points: np.ndarray, k: int, starts: int = 8, iterations: int = 30, seed: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """Centres (k, 3) and radii (k,) [m] of spheres covering ``points`` (N, 3) (module doc)."""
    rng = np.random.default_rng(seed)
    best, best_volume = None, np.inf
    for _ in range(starts):
        centres = points[rng.choice(len(points), k, replace=False)]
        for _ in range(iterations):
            owner = np.argmin(np.linalg.norm(points[:, None] - centres[None], axis=2), axis=1)
            for j in range(k):
                mine = points[owner == j]
                if len(mine):
                    centres[j] = 0.5 * (mine.min(axis=0) + mine.max(axis=0))
        owner = np.argmin(np.linalg.norm(points[:, None] - centres[None], axis=2), axis=1)
        radii = np.array(
            [np.linalg.norm(points[owner == j] - centres[j], axis=1).max(initial=0.0) for j in range(k)]
        )
        volume = float((radii**3).sum())
        if volume < best_volume:
            best, best_volume = (centres.copy(), radii), volume
    return best


def coverage(points: np.ndarray, centres: np.ndarray, radii: np.ndarray) -> tuple[float, float]:
    """(Fraction of ``points`` inside the union, largest distance [m] of a point outside it)."""
    gap = (np.linalg.norm(points[:, None] - centres[None], axis=2) - radii[None]).min(axis=1)
    return float((gap <= 1e-9).mean()), float(max(0.0, gap.max()))
