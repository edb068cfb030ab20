"""The table as a half-space: h = z_sphere - radius - margin - z_table [m]; d = e_z.

A distance, so ||d|| = 1 and h is its own (exact) lower bound. The table does not move.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from semsafe.compiled import kernel
from semsafe.control.barriers.barrier import Barrier
from semsafe.control.barriers.class_k import ClassK
from semsafe.control.barriers.kind import BarrierKind, barrier_table, register_rows


class TablePlaneRows(NamedTuple):
    """The table-plane kind's token; its parameters: column 0 the ``offset`` = radius + margin
    + z_table [m] of h = z - offset."""


@kernel(inline="always")
def table_plane_row(params, i, xa, ya, za, xb, yb, zb):
    """(h, d, h_t) of row i at the sphere centre p_a [m]."""
    return za - params[i, 0], 0.0, 0.0, 1.0, 0.0


@kernel(inline="always")
def table_plane_bound(params, i, xa, ya, za, xb, yb, zb):
    """h itself (exact), ||d|| = 1, a static plane."""
    return za - params[i, 0], 1.0, 0.0, True


register_rows(TablePlaneRows, table_plane_row, table_plane_bound)


class TableBarrier(BarrierKind):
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
        sphere = np.asarray(sphere_indices, dtype=np.int64)
        offset = np.asarray(radii, float)[sphere] + margin + z_table
        self.table = barrier_table(TablePlaneRows(), sphere, np.full(sphere.size, -1), offset[:, None])
        self.barriers = tuple(Barrier("table", f"table/{n}", obj="table") for n in names)
        self.class_k = (class_k,) * len(self.barriers)
