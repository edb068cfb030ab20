"""Compiled barrier kernels on superquadrics, for (point, superquadric) pairs: the barrier
h = F - 1 with its joint-space gradient by the chain rule, and the gauges of points moved by a
set of shifts. The gauge F is ``superquadric.gauge_point`` (inlined here; an edit of it
recompiles these kernels: ``semsafe.compiled``).
"""

from __future__ import annotations

import numpy as np

from semsafe.compiled import kernel
from semsafe.geometry.superquadric import gauge_point


@kernel
def gauge_jacobian_rows(points, point_jacobians, point_idx, packed):
    """F - 1 (K,) and d(F - 1)/dq (K, n) for K (point, superquadric) pairs, by the chain rule.

    Row k pairs point ``point_idx[k]`` of ``points`` (P, 3) [m], whose Jacobian is
    ``point_jacobians[point_idx[k]]`` (3, n), with packed superquadric k (``pack``).
    """
    m = point_idx.size
    n = point_jacobians.shape[2]
    h = np.empty(m)
    G = np.empty((m, n))
    for r in range(m):
        s = point_idx[r]
        f, gx, gy, gz = gauge_point(points[s, 0], points[s, 1], points[s, 2], packed, r)
        h[r] = f - 1.0
        for j in range(n):
            G[r, j] = (
                gx * point_jacobians[s, 0, j] + gy * point_jacobians[s, 1, j] + gz * point_jacobians[s, 2, j]
            )
    return h, G


@kernel
def shifted_gauges(points, point_idx, packed, shifts):
    """Gauge F (C, K) of K (point, superquadric) pairs, every point moved by each of C shifts.

    Row k pairs point ``point_idx[k]`` of ``points`` (P, 3) [m] with packed superquadric k;
    ``shifts`` (C, 3) [m] are translations of all points together (a held object moved).
    """
    c_count, k_count = shifts.shape[0], point_idx.size
    f = np.empty((c_count, k_count))
    for c in range(c_count):
        for r in range(k_count):
            s = point_idx[r]
            f[c, r] = gauge_point(
                points[s, 0] + shifts[c, 0],
                points[s, 1] + shifts[c, 1],
                points[s, 2] + shifts[c, 2],
                packed,
                r,
            )[0]
    return f
