"""Barriers between robot spheres and superquadric envelopes: h = F(p_sphere) - 1.

Each row pairs one sphere with one superquadric that already contains the obstacle (or the
forbidden region) grown by the sphere's radius and the filter's margin, so the sphere is clear
of the obstacle whenever its centre is outside the superquadric (``F >= 1``). ``F`` is the
superquadric gauge (``semsafe.geometry.superquadric``): convex, degree-one homogeneous, so
``h`` scales like a distance divided by the envelope size. Gradient:
``dh/dq = (dF/dp)^T J_p(sphere)``. All rows are evaluated in one compiled call.
"""

from __future__ import annotations

import numpy as np

from semsafe.control.barrier import Barrier, BarrierGroup
from semsafe.control.class_k import ClassK
from semsafe.geometry.superquadric import Superquadric, gauge_jacobian_rows, pack
from semsafe.robots.kinematics import KinematicsState


class SuperquadricBarriers(BarrierGroup):
    """Rows (sphere index, superquadric envelope, class-K function), with provenance."""

    def __init__(
        self,
        sphere_indices: list[int],
        envelopes: list[Superquadric],
        barriers: list[Barrier],
        class_k: list[ClassK],
    ) -> None:
        if not (len(sphere_indices) == len(envelopes) == len(barriers) == len(class_k)):
            raise ValueError("sphere_indices, envelopes, barriers and class_k must have equal lengths")
        self.barriers = tuple(barriers)
        self.class_k = tuple(class_k)
        self.envelopes = tuple(envelopes)
        self._idx = np.asarray(sphere_indices, dtype=np.int64)
        self._packed = pack(
            np.array([e.center for e in envelopes], float).reshape(-1, 3),
            np.array([e.rotation for e in envelopes], float).reshape(-1, 3, 3),
            np.array([e.scale for e in envelopes], float).reshape(-1, 3),
            np.array([e.epsilon for e in envelopes], float).reshape(-1, 2),
        )

    def compute(self, state: KinematicsState) -> tuple[np.ndarray, np.ndarray]:
        return gauge_jacobian_rows(state.p_spheres, state.J_spheres, self._idx, self._packed)
