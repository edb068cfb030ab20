"""The best-supported plane among hypotheses through point triples (RANSAC's scoring step).

Each triple (a_i, b_i, c_i) spans a plane with unit normal n_i = (b_i - a_i) x (c_i - a_i) / |.|
through a_i; its support is the number of points p with |n_i . (p - a_i)| < tolerance. Callers
draw the triples their own way (the table segmenter's RANSAC, a union's planar split).
"""

from __future__ import annotations

import numpy as np


def best_supported_plane(
    points: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray, tolerance: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(unit normal n (3,), point a on the plane (3,), inlier mask (N,)) of the first plane with
    the most ``points`` (N, 3) [m] within ``tolerance`` [m], among the planes through the
    triples ``a``, ``b``, ``c`` (T, 3) each; None when every triple is collinear."""
    normals = np.cross(b - a, c - a)
    norms = np.linalg.norm(normals, axis=1)
    ok = norms > 1e-12
    if not ok.any():
        return None
    normals, a = normals[ok] / norms[ok, None], a[ok]
    inliers = np.abs(points @ normals.T - np.sum(normals * a, axis=1)) < tolerance
    k = int(np.argmax(inliers.sum(axis=0)))
    return normals[k], a[k], inliers[:, k]
