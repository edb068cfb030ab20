"""Self collision between sphere pairs: h = ||p_i - p_j|| - r_i - r_j - margin [m].

Gradient: dh/dq = n^T (J_i - J_j) with n = (p_i - p_j) / ||p_i - p_j||. The distance between
two points is convex in their difference, which the discrete-time argument of the filter uses.
Coincident centres (a degenerate, deeply violated pair) give a zero gradient, so the row is
infeasible and the filter stops.
"""

from __future__ import annotations

import numpy as np

from semsafe.compiled import kernel
from semsafe.control.barrier import Barrier, BarrierGroup
from semsafe.control.class_k import ClassK
from semsafe.robots.kinematics import KinematicsState


@kernel
def _rows(p, J, ii, jj, offset):
    m = ii.size
    n = J.shape[2]
    h = np.empty(m)
    G = np.empty((m, n))
    for r in range(m):
        i, j = ii[r], jj[r]
        dx, dy, dz = p[i, 0] - p[j, 0], p[i, 1] - p[j, 1], p[i, 2] - p[j, 2]
        dist = np.sqrt(dx * dx + dy * dy + dz * dz)
        h[r] = dist - offset[r]
        inv = 1.0 / max(dist, 1e-12)
        nx, ny, nz = dx * inv, dy * inv, dz * inv
        for k in range(n):
            G[r, k] = (
                nx * (J[i, 0, k] - J[j, 0, k])
                + ny * (J[i, 1, k] - J[j, 1, k])
                + nz * (J[i, 2, k] - J[j, 2, k])
            )
    return h, G


class SelfCollisionBarriers(BarrierGroup):
    """Rows for the given sphere index pairs."""

    def __init__(
        self,
        pairs: list[tuple[int, int]],
        radii: np.ndarray,
        margin: float,
        names: list[str],
        class_k: ClassK,
    ) -> None:
        pairs_arr = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        self.pairs = pairs_arr
        """Sphere index pairs (m, 2)."""
        self._i, self._j = pairs_arr[:, 0].copy(), pairs_arr[:, 1].copy()
        radii = np.asarray(radii, float)
        self.offset = radii[self._i] + radii[self._j] + margin
        """r_i + r_j + margin of every pair (m,) [m]: h = distance - offset."""
        self.barriers = tuple(Barrier("self", f"self/{names[i]}/{names[j]}") for i, j in pairs_arr)
        self.class_k = (class_k,) * len(self.barriers)

    def compute(self, state: KinematicsState) -> tuple[np.ndarray, np.ndarray]:
        return _rows(state.p_spheres, state.J_spheres, self._i, self._j, self.offset)
