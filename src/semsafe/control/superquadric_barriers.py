"""Barriers between robot spheres and superquadric envelopes: h = F(p_sphere) - 1.

Each row pairs one sphere with one superquadric that already contains the obstacle (or the
forbidden region) grown by the sphere's radius and the filter's margin, so the sphere is clear
of the obstacle whenever its centre is outside the superquadric (``F >= 1``). ``F`` is the
superquadric gauge (``semsafe.geometry.superquadric``): convex, degree-one homogeneous, so
``h`` scales like a distance divided by the envelope size. Gradient:
``dh/dq = (dF/dp)^T J_p(sphere)``. All rows are evaluated in one compiled call.

Escape sideways. A region extruded along z (``above``, ``below``: the registry's ``extrude``
rule) is a column standing on or hanging from its object; inside it, the gauge's gradient near
the column's end points along z, straight through the object. Such a row, once violated
(h < 0), is evaluated at the sphere centre moved to the envelope's mid-height,
p' = (p_x, p_y, c_z): its value is the horizontal penetration and its gradient
``dh/dq = (dF/dx) J_x + (dF/dy) J_y`` points out through the column's side. Outside (h >= 0)
the row is the usual one, so the safe set and its guarantee are unchanged.
"""

from __future__ import annotations

import numpy as np

from semsafe.control.barrier import Barrier, BarrierGroup
from semsafe.control.class_k import ClassK
from semsafe.geometry.superquadric import Superquadric, gauge_point, pack
from semsafe.geometry.superquadric_barrier_rows import gauge_jacobian_rows
from semsafe.robots.kinematics import KinematicsState


class SuperquadricBarriers(BarrierGroup):
    """Rows (sphere index, superquadric envelope, class-K function), with provenance."""

    def __init__(
        self,
        sphere_indices: list[int],
        envelopes: list[Superquadric],
        barriers: list[Barrier],
        class_k: list[ClassK],
        sideways: list[bool] | None = None,
    ) -> None:
        if not (len(sphere_indices) == len(envelopes) == len(barriers) == len(class_k)):
            raise ValueError("sphere_indices, envelopes, barriers and class_k must have equal lengths")
        self.barriers = tuple(barriers)
        self.class_k = tuple(class_k)
        self.envelopes = tuple(envelopes)
        self.sphere_indices = np.asarray(sphere_indices, dtype=np.int64)
        """The robot sphere of every row (m,)."""
        self._sideways = np.zeros(len(barriers), bool) if sideways is None else np.asarray(sideways, bool)
        self._center_z = np.array([e.center[2] for e in envelopes], float)
        self.packed = pack(  # the envelopes, one row each (``pack``)
            np.array([e.center for e in envelopes], float).reshape(-1, 3),
            np.array([e.rotation for e in envelopes], float).reshape(-1, 3, 3),
            np.array([e.scale for e in envelopes], float).reshape(-1, 3),
            np.array([e.epsilon for e in envelopes], float).reshape(-1, 2),
        )

    def warm_up(self) -> None:
        """Compile the sideways rows' kernel (called only inside a region)."""
        if len(self):
            gauge_point(0.0, 0.0, 1.0, self.packed, 0)

    def compute(self, state: KinematicsState) -> tuple[np.ndarray, np.ndarray]:
        h, G = gauge_jacobian_rows(state.p_spheres, state.J_spheres, self.sphere_indices, self.packed)
        for r in np.flatnonzero(self._sideways & (h < 0.0)):  # module doc: escape sideways
            s = self.sphere_indices[r]
            x, y = state.p_spheres[s, :2]
            f, gx, gy, _ = gauge_point(x, y, self._center_z[r], self.packed, r)
            h[r] = f - 1.0
            G[r] = gx * state.J_spheres[s, 0] + gy * state.J_spheres[s, 1]
        return h, G
