"""Self collision between sphere pairs: h = ||p_i - p_j|| - r_i - r_j - margin [m].

Gradient: dh/dq = n^T (J_i - J_j) with n = (p_i - p_j) / ||p_i - p_j||. The distance between
two points is convex in their difference, which the discrete-time argument of the filter uses.
Coincident centres (a degenerate, deeply violated pair) give a zero gradient, so the row is
infeasible and the filter stops.
"""

from __future__ import annotations

import numpy as np

from semsafe.control.barrier import Barrier, BarrierGroup
from semsafe.robots.kinematics import KinematicsState


class SelfCollisionBarriers(BarrierGroup):
    """Rows for the given sphere index pairs."""

    def __init__(
        self, pairs: list[tuple[int, int]], radii: np.ndarray, margin: float, names: list[str]
    ) -> None:
        pairs_arr = np.asarray(pairs, dtype=int).reshape(-1, 2)
        self._i, self._j = pairs_arr[:, 0], pairs_arr[:, 1]
        radii = np.asarray(radii, float)
        self._offset = radii[self._i] + radii[self._j] + margin
        self.barriers = tuple(
            Barrier("self", f"self/{names[i]}/{names[j]}") for i, j in pairs_arr
        )

    def compute(self, state: KinematicsState) -> tuple[np.ndarray, np.ndarray]:
        d = state.p_spheres[self._i] - state.p_spheres[self._j]
        dist = np.linalg.norm(d, axis=1)
        n = d / np.maximum(dist, 1e-12)[:, None]
        jac = np.einsum("mk,mkn->mn", n, state.J_spheres[self._i] - state.J_spheres[self._j])
        return dist - self._offset, jac
