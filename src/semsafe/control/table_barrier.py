"""The table as a half-space: h = z_sphere - radius - margin - z_table [m]; dh/dq = e_z^T J_p."""

from __future__ import annotations

import numpy as np

from semsafe.control.barrier import Barrier, BarrierGroup
from semsafe.control.class_k import ClassK
from semsafe.robots.kinematics import KinematicsState


class TableBarrier(BarrierGroup):
    """Keeps spheres above the table top at ``z_table`` [m] (every sphere not exempt)."""

    def __init__(
        self,
        sphere_indices: list[int],
        radii: np.ndarray,
        margin: float,
        names: list[str],
        class_k: ClassK,
        z_table: float = 0.0,
    ) -> None:
        self.sphere_indices = np.asarray(sphere_indices, dtype=np.int64)
        """The sphere of every row (m,)."""
        self.offset = np.asarray(radii, float)[self.sphere_indices] + margin + z_table
        """radius + margin + z_table of every row (m,) [m]: h = z - offset."""
        self.barriers = tuple(Barrier("table", f"table/{n}", obj="table") for n in names)
        self.class_k = (class_k,) * len(self.barriers)

    def compute(self, state: KinematicsState) -> tuple[np.ndarray, np.ndarray]:
        idx = self.sphere_indices
        return state.p_spheres[idx, 2] - self.offset, state.J_spheres[idx, 2, :]
