"""Points on true surfaces, as a depth camera would see them: for simulation and benchmarks.

``sample_surface`` draws points uniformly by area on a box, cylinder or sphere primitive (with
outward normals); ``sample_superquadric`` on any superquadric (uniform by area: rays from the
centre, rejection by the area each covers); ``sample_union`` on the boundary of a union of
either. ``camera_facing`` keeps the points whose normal faces at least one of the given camera
positions (a partial view), and ``corrupt`` adds Gaussian noise [m] and a fraction of uniform
outliers in the padded bounding box.
"""

from __future__ import annotations

import numpy as np

from semsafe.geometry.shapes.primitives import Primitive
from semsafe.geometry.shapes.superquadric import Superquadric


def sample_surface(part: Primitive, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(points (n, 3), outward normals (n, 3)) uniform by area on a primitive, world frame."""
    if part.shape == "sphere":
        normal = rng.normal(size=(n, 3))
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        return part.position + part.size[0] * normal, normal
    if part.shape == "box":
        h = part.half_extents
        areas = np.array([h[1] * h[2], h[1] * h[2], h[0] * h[2], h[0] * h[2], h[0] * h[1], h[0] * h[1]])
        face = rng.choice(6, size=n, p=areas / areas.sum())
        local = rng.uniform(-1.0, 1.0, size=(n, 3)) * h
        axis, sign = face // 2, np.where(face % 2 == 0, 1.0, -1.0)
        local[np.arange(n), axis] = sign * h[axis]
        normal_local = np.zeros((n, 3))
        normal_local[np.arange(n), axis] = sign
    else:
        r, height = part.size
        side, cap = 2 * np.pi * r * height, np.pi * r * r
        kind = rng.choice(3, size=n, p=np.array([side, cap, cap]) / (side + 2 * cap))
        ang = rng.uniform(0, 2 * np.pi, n)
        rad = np.where(kind == 0, r, r * np.sqrt(rng.uniform(0, 1, n)))
        z = np.where(
            kind == 0, rng.uniform(-height / 2, height / 2, n), np.where(kind == 1, height / 2, -height / 2)
        )
        local = np.stack([rad * np.cos(ang), rad * np.sin(ang), z], axis=1)
        normal_local = np.where(
            (kind == 0)[:, None],
            np.stack([np.cos(ang), np.sin(ang), np.zeros(n)], axis=1),
            np.stack([np.zeros(n), np.zeros(n), np.where(kind == 1, 1.0, -1.0)], axis=1),
        )
    return part.position + local @ part.rotation.T, normal_local @ part.rotation.T


def sample_superquadric(sq: Superquadric, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(points (n, 3), outward normals (n, 3)) on the surface, uniform by area.

    The gauge F is convex and degree-1 homogeneous about the centre, so the ray along a unit
    direction u meets the surface once, at c + u / F(c + u). Directions are drawn uniformly on
    the sphere and kept with probability proportional to the area each one covers,
    dA / dOmega = r^2 / (n . u) (r the ray length, n the unit normal): rejection sampling
    against the largest weight of the first batch.
    """
    chunks: list[np.ndarray] = []
    count, w_max = 0, None
    while count < n:
        u = rng.normal(size=(4 * n, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        r = 1.0 / sq.gauge(sq.center + u)[0]
        points = sq.center + u * r[:, None]
        _, grad = sq.gauge(points)
        normal = grad / np.maximum(np.linalg.norm(grad, axis=1, keepdims=True), 1e-12)
        w = r**2 / np.maximum(np.einsum("ij,ij->i", normal, u), 1e-9)
        w_max = w.max() if w_max is None else w_max
        keep = rng.uniform(0.0, w_max, len(w)) < w
        chunks.append(np.hstack([points[keep], normal[keep]]))
        count += int(keep.sum())
    both = np.vstack(chunks)[:n]
    return both[:, :3], both[:, 3:]


def sample_union(
    parts: list[Primitive | Superquadric], n_per_part: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """(points (M, 3), outward normals (M, 3)) on the boundary of a union of parts: each part
    sampled with ``n_per_part`` points, of which those strictly inside another part are
    dropped (a face buried in the union is no surface of it, and no camera sees it)."""
    samples = [
        sample_surface(p, n_per_part, rng)
        if isinstance(p, Primitive)
        else sample_superquadric(p, n_per_part, rng)
        for p in parts
    ]
    points, normals = [], []
    for k, (pts, nrm) in enumerate(samples):
        outside = np.ones(len(pts), dtype=bool)
        for j, other in enumerate(parts):
            if j != k:
                outside &= _depth_inside(other, pts) <= 1e-9
        points.append(pts[outside])
        normals.append(nrm[outside])
    return np.vstack(points), np.vstack(normals)


def even_subsample(points: np.ndarray, n: int, cell: float, rng: np.random.Generator) -> np.ndarray:
    """``n`` of ``points`` (N, 3) [m] (all, if fewer) spread evenly over the surface they sample:
    one random point per occupied cubic cell of side ``cell`` [m], then ``n`` of those at
    random, as a voxel filter leaves a sensor's cloud. ``sample_union`` samples every part
    with the same count, so a mug's small handle is many times denser than its body; an even
    subsample has the density of a measured cloud."""
    keys = np.floor(np.asarray(points) / cell).astype(np.int64)
    order = rng.permutation(len(points))
    _, first = np.unique(keys[order], axis=0, return_index=True)
    kept = order[first]
    return points[kept if len(kept) <= n else rng.choice(kept, n, replace=False)]


def _depth_inside(part: Primitive | Superquadric, points: np.ndarray) -> np.ndarray:
    """A positive number for points strictly inside ``part``, <= 0 outside or on it."""
    if isinstance(part, Primitive):
        return -part.signed_distance(points)
    return 1.0 - part.gauge(points)[0]


def camera_facing(points: np.ndarray, normals: np.ndarray, cameras: np.ndarray) -> np.ndarray:
    """Mask of points whose normal faces at least one camera position (C, 3) [m]."""
    to_cam = np.asarray(cameras)[None, :, :] - points[:, None, :]
    return np.any(np.einsum("nk,nck->nc", normals, to_cam) > 0.0, axis=1)


def corrupt(
    points: np.ndarray, noise: float, outlier_fraction: float, rng: np.random.Generator
) -> np.ndarray:
    """Points with Gaussian noise of std ``noise`` [m] plus uniform outliers in the padded box."""
    noisy = points + rng.normal(scale=noise, size=points.shape)
    k = round(outlier_fraction * len(points))
    if k == 0:
        return noisy
    lo, hi = points.min(axis=0), points.max(axis=0)
    pad = 0.25 * (hi - lo) + 0.01
    return np.vstack([noisy, rng.uniform(lo - pad, hi + pad, size=(k, 3))])
