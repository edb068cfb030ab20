"""Self collision between sphere pairs: h = ||p_a - p_b|| - r_a - r_b - margin [m].

d = (p_a - p_b) / ||p_a - p_b||, so dh/dq = d^T (J_a - J_b). The distance between two points
is convex in their difference, which the discrete-time argument of the filter uses. Coincident
centres (a degenerate, deeply violated pair) give a zero gradient, so the row is infeasible
and the filter stops. A distance: ||d|| = 1, and h is its own (exact) lower bound.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from semsafe.compiled import kernel
from semsafe.control.barriers.barrier import Barrier
from semsafe.control.barriers.class_k import ClassK
from semsafe.control.barriers.kind import BarrierKind, barrier_table, register_rows


class SpherePairRows(NamedTuple):
    """The sphere-pair kind's token; its parameters: column 0 the ``offset`` = r_a + r_b +
    margin [m] of h = distance - offset."""


@kernel(inline="always")
def sphere_pair_row(params, i, xa, ya, za, xb, yb, zb):
    """(h, d, h_t) of row i at the pair's centres p_a, p_b [m]."""
    dx, dy, dz = xa - xb, ya - yb, za - zb
    dist = np.sqrt(dx * dx + dy * dy + dz * dz)
    inv = 1.0 / max(dist, 1e-12)
    return dist - params[i, 0], dx * inv, dy * inv, dz * inv, 0.0


@kernel(inline="always")
def sphere_pair_bound(params, i, xa, ya, za, xb, yb, zb):
    """h itself (exact), ||d|| = 1, both ends on the arm."""
    dx, dy, dz = xa - xb, ya - yb, za - zb
    return np.sqrt(dx * dx + dy * dy + dz * dz) - params[i, 0], 1.0, 0.0, True


register_rows(SpherePairRows, sphere_pair_row, sphere_pair_bound)


class SelfCollisionBarriers(BarrierKind):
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
        a, b = pairs_arr[:, 0].copy(), pairs_arr[:, 1].copy()
        radii = np.asarray(radii, float)
        self.table = barrier_table(SpherePairRows(), a, b, (radii[a] + radii[b] + margin)[:, None])
        self.barriers = tuple(Barrier("self", f"self/{names[i]}/{names[j]}") for i, j in pairs_arr)
        self.class_k = (class_k,) * len(self.barriers)
