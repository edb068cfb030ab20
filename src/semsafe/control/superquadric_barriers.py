"""Barriers between robot spheres and superquadric envelopes: h = F(p_sphere) - 1.

Each row pairs one sphere with one superquadric that already contains the obstacle (or the
forbidden region) grown by the sphere's radius and the filter's margin, so the sphere is clear
of the obstacle whenever its centre is outside the superquadric (``F >= 1``). ``F`` is the
superquadric gauge (``semsafe.geometry.superquadric``): convex, degree-one homogeneous, so
``h`` scales like a distance divided by the envelope size. Gradient:
``dh/dq = (dF/dp)^T J_p(sphere)``. All rows are evaluated in one batched call.
"""

from __future__ import annotations

import numpy as np

from semsafe.control.barrier import Barrier, BarrierGroup
from semsafe.geometry.superquadric import Superquadric, gauge_batch
from semsafe.robots.kinematics import KinematicsState


class SuperquadricBarriers(BarrierGroup):
    """Rows (sphere index, superquadric envelope), with provenance."""

    def __init__(
        self, sphere_indices: list[int], envelopes: list[Superquadric], barriers: list[Barrier]
    ) -> None:
        if not (len(sphere_indices) == len(envelopes) == len(barriers)):
            raise ValueError("sphere_indices, envelopes and barriers must have equal lengths")
        self.barriers = tuple(barriers)
        self.envelopes = tuple(envelopes)
        self._idx = np.asarray(sphere_indices, dtype=int)
        self._centers = np.array([e.center for e in envelopes], float).reshape(-1, 3)
        self._rotations = np.array([e.rotation for e in envelopes], float).reshape(-1, 3, 3)
        self._scales = np.array([e.scale for e in envelopes], float).reshape(-1, 3)
        self._eps = np.array([e.epsilon for e in envelopes], float).reshape(-1, 2)

    def compute(self, state: KinematicsState) -> tuple[np.ndarray, np.ndarray]:
        if len(self._idx) == 0:
            return np.zeros(0), np.zeros((0, state.q.size))
        f_value, grad = gauge_batch(
            state.p_spheres[self._idx], self._centers, self._rotations, self._scales, self._eps
        )
        jac = np.einsum("mk,mkn->mn", grad, state.J_spheres[self._idx])
        return f_value - 1.0, jac
