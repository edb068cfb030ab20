"""Barriers between robot spheres and superquadric envelopes: h = F(p_sphere) - 1.

Each row pairs one sphere with one superquadric that already contains the obstacle (or the
forbidden region) grown by the sphere's radius and the filter's margin, so the sphere is clear
of the obstacle whenever its centre is outside the superquadric (``F >= 1``). ``F`` is the
superquadric gauge (``semsafe.geometry.shapes.superquadric``): convex, degree-one homogeneous, so
``h`` scales like a distance divided by the envelope size; d = dF/dp.

Broad-phase bound. At the local point x = R^T (p - c) / a of an envelope with scales a and
exponents eps <= 2: h_lb = max_i |x_i| - 1, as F >= max_i |x_i| (the envelope lies in its box);
||dF/dp|| <= 1 / r_in, the inradius r_in = min(a) when both eps <= 1 (the envelope contains its
ellipsoid), else 1 / ||1 / a|| (it contains the octahedron sum |x_i| / a_i <= 1).

Escape sideways. A region extruded along z (``above``, ``below``: the registry's ``extrude``
rule) is a column standing on or hanging from its object; inside it, the gauge's gradient near
the column's end points along z, straight through the object. Such a row, once violated
(h < 0), is evaluated at the sphere centre moved to the envelope's mid-height,
p' = (p_x, p_y, c_z): its value is the horizontal penetration and its gradient
d = (dF/dx, dF/dy, 0) points out through the column's side. Outside (h >= 0) the row is the
usual one, so the safe set and its guarantee are unchanged.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from semsafe.compiled import kernel
from semsafe.control.barriers.barrier import Barrier
from semsafe.control.barriers.class_k import ClassK
from semsafe.control.barriers.kind import BarrierKind, barrier_table, register_rows
from semsafe.geometry.shapes.superquadric import PACKED_WIDTH, Superquadric, gauge_point, pack

LIPSCHITZ, SIDEWAYS = PACKED_WIDTH, PACKED_WIDTH + 1
"""Columns of the envelope kind's parameters after its packed superquadric (``pack``): the
bound on ||dF/dp|| [1/m] and whether the row escapes sideways (1.0) (module doc)."""


class EnvelopeRows(NamedTuple):
    """The envelope kind's token; its parameters: the packed superquadric (columns 0 to
    PACKED_WIDTH - 1), ``LIPSCHITZ`` and ``SIDEWAYS``."""


@kernel(inline="always")
def envelope_row(params, i, xa, ya, za, xb, yb, zb):
    """(h, d, h_t) of row i at the sphere centre p_a [m] (module doc; a static envelope)."""
    f, d0, d1, d2 = gauge_point(xa, ya, za, params, i)
    if f < 1.0 and params[i, SIDEWAYS] > 0.0:
        f, d0, d1, _ = gauge_point(xa, ya, params[i, 2], params, i)
        d2 = 0.0
    return f - 1.0, d0, d1, d2, 0.0


@kernel(inline="always")
def envelope_bound(params, i, xa, ya, za, xb, yb, zb):
    """(max_i |x_i| - 1, the row's Lipschitz bound, 0, not exact) (module doc)."""
    P = params
    dx, dy, dz = xa - P[i, 0], ya - P[i, 1], za - P[i, 2]
    x0 = (P[i, 3] * dx + P[i, 6] * dy + P[i, 9] * dz) * P[i, 12]
    x1 = (P[i, 4] * dx + P[i, 7] * dy + P[i, 10] * dz) * P[i, 13]
    x2 = (P[i, 5] * dx + P[i, 8] * dy + P[i, 11] * dz) * P[i, 14]
    return max(abs(x0), abs(x1), abs(x2)) - 1.0, P[i, LIPSCHITZ], 0.0, False


register_rows(EnvelopeRows, envelope_row, envelope_bound)


def lipschitz_bounds(packed: np.ndarray) -> np.ndarray:
    """Bound on ||dF/dp|| (M,) [1/m] of packed envelopes (M, PACKED_WIDTH) (module doc)."""
    inv_scale = packed[:, 12:15]
    both_round = (packed[:, 15] >= 1.0) & (packed[:, 16] >= 1.0)  # 2 / eps - 1 >= 1
    return np.where(both_round, inv_scale.max(axis=1), np.linalg.norm(inv_scale, axis=1))


class EnvelopeBarriers(BarrierKind):
    """Rows (sphere index, superquadric envelope, class-K function), with provenance.
    ``params`` are the rows' parameters before the table is made (a subclass adds columns)."""

    token = EnvelopeRows()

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
        m = len(barriers)
        packed = pack(
            np.array([e.center for e in envelopes], float).reshape(-1, 3),
            np.array([e.rotation for e in envelopes], float).reshape(-1, 3, 3),
            np.array([e.scale for e in envelopes], float).reshape(-1, 3),
            np.array([e.epsilon for e in envelopes], float).reshape(-1, 2),
        ).reshape(-1, PACKED_WIDTH)
        escapes = np.zeros(m) if sideways is None else np.asarray(sideways, float).reshape(m)
        self.params = np.column_stack([packed, lipschitz_bounds(packed), escapes])
        self.table = barrier_table(
            self.token, np.asarray(sphere_indices).reshape(m), np.full(m, -1), self.extra_columns(self.params)
        )

    def extra_columns(self, params: np.ndarray) -> np.ndarray:
        """The table's parameters (m, width) from the envelope columns (a subclass adds its own)."""
        return params
