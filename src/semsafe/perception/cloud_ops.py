"""Point-cloud operations of the mapping pipeline, on NumPy and SciPy.

Open3D has the same operations, but its wheels need system libraries (libusb) that a fresh
machine lacks and bring a web stack (dash, flask) with them; these few are short and exact.

- ``voxel_downsample``: the centroid of the points in each occupied voxel (side ``voxel``).
- ``euclidean_clusters``: connected components of the graph joining points closer than
  ``radius`` (PCL's Euclidean cluster extraction), optionally only where a feature (colour)
  changes by little between neighbours (as PCL's colour-based region growing).
- ``dense_clusters``: DBSCAN on cells of side eps / 2 (core cells, their components,
  border cells); the clusters that are not small next to the largest (denoising).
- ``ransac_plane``: the plane with most inliers within ``tolerance`` among random triples
  (``geometry.fitting.plane_hypotheses``), refined by least squares on its inliers.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from semsafe.geometry.fitting.plane_hypotheses import best_supported_plane


def voxel_keys(points: np.ndarray, voxel: float) -> np.ndarray:
    """One int64 per point naming its voxel (21 bits per axis: +-1e6 voxels)."""
    k = np.floor(points / voxel).astype(np.int64) + (1 << 20)
    return (k[:, 0] << 42) | (k[:, 1] << 21) | k[:, 2]


def voxel_downsample(points: np.ndarray, voxel: float, colors: np.ndarray | None = None):
    """(points (M, 3), colours (M, 3) or None): one centroid per occupied voxel [m]."""
    if len(points) == 0:
        return points, colors
    _, inverse, counts = np.unique(voxel_keys(points, voxel), return_inverse=True, return_counts=True)
    out = np.stack([np.bincount(inverse, points[:, i], len(counts)) for i in range(3)], axis=1)
    out /= counts[:, None]
    if colors is None:
        return out, None
    col = np.stack([np.bincount(inverse, colors[:, i].astype(float), len(counts)) for i in range(3)], axis=1)
    return out, np.round(col / counts[:, None]).astype(np.uint8)


def _components(
    points: np.ndarray,
    radius: float,
    nodes: np.ndarray | None = None,
    features: np.ndarray | None = None,
    max_step: float = np.inf,
) -> np.ndarray:
    """Component label of every point (or of ``nodes``) in the radius graph, without the
    edges whose ``features`` (N, F) differ by more than ``max_step`` (Euclidean)."""
    pts = points if nodes is None else points[nodes]
    pairs = cKDTree(pts).query_pairs(radius, output_type="ndarray")
    if features is not None and len(pairs):
        f = features if nodes is None else features[nodes]
        pairs = pairs[np.linalg.norm(f[pairs[:, 0]] - f[pairs[:, 1]], axis=1) <= max_step]
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(pts), len(pts)))
    return connected_components(graph, directed=False)[1]


def euclidean_clusters(
    points: np.ndarray,
    radius: float,
    min_points: int = 1,
    features: np.ndarray | None = None,
    max_step: float = np.inf,
) -> list[np.ndarray]:
    """Index arrays of the clusters of ``points`` (N, 3) with >= ``min_points``, largest first;
    with ``features``, neighbours join only when their features differ by <= ``max_step``."""
    if len(points) == 0:
        return []
    labels = _components(points, radius, features=features, max_step=max_step)
    clusters = [np.flatnonzero(labels == k) for k in np.unique(labels)]
    return sorted((c for c in clusters if len(c) >= min_points), key=len, reverse=True)


def dense_clusters(points: np.ndarray, eps: float, min_points: int, min_share: float = 0.1) -> np.ndarray:
    """Mask (N,) of the large DBSCAN-like clusters, computed on cells of side eps / 2.

    A cell is a core cell when the points in the cells within ``eps`` of it number at least
    ``min_points``; core cells closer than ``eps`` are joined; every component holding at
    least ``min_share`` of the largest one's points is kept (a monitor's stand and screen,
    seen apart), with every point whose cell lies within ``eps`` of one (border points).
    """
    n = len(points)
    if n == 0:
        return np.zeros(0, dtype=bool)
    _, first, cell_of, counts = np.unique(
        voxel_keys(points, eps / 2.0), return_index=True, return_inverse=True, return_counts=True
    )
    centres = np.floor(points[first] / (eps / 2.0)) * (eps / 2.0) + eps / 4.0
    pairs = cKDTree(centres).query_pairs(eps, output_type="ndarray")
    density = counts.astype(float).copy()
    np.add.at(density, pairs[:, 0], counts[pairs[:, 1]])
    np.add.at(density, pairs[:, 1], counts[pairs[:, 0]])
    core = np.flatnonzero(density >= min_points)
    if len(core) == 0:
        return np.ones(n, dtype=bool)  # too sparse to judge: keep everything
    labels = _components(centres, eps, core)
    weight = np.bincount(labels, counts[core])
    biggest = core[np.isin(labels, np.flatnonzero(weight >= min_share * weight.max()))]
    keep_cell = np.zeros(len(centres), dtype=bool)
    keep_cell[biggest] = True
    near = cKDTree(centres[biggest]).query(centres, distance_upper_bound=eps)[0] <= eps
    return (keep_cell | near)[cell_of]


def ransac_plane(
    points: np.ndarray, tolerance: float, iterations: int = 200, rng: np.random.Generator | None = None
) -> tuple[np.ndarray, float, np.ndarray]:
    """(unit normal n (3,), offset d, inlier mask (N,)) of the plane n . p + d = 0."""
    rng = rng or np.random.default_rng(0)
    n_pts = len(points)
    if n_pts < 3:
        raise ValueError("a plane needs at least three points")
    a, b, c = (points[rng.integers(0, n_pts, iterations)] for _ in range(3))
    plane = best_supported_plane(points, a, b, c, tolerance)
    if plane is None:
        raise ValueError("the points are collinear: no plane")
    best = plane[2]
    centre = points[best].mean(axis=0)
    normal = np.linalg.svd(points[best] - centre, full_matrices=False)[2][2]
    d = -float(normal @ centre)
    return normal, d, np.abs(points @ normal + d) < tolerance
