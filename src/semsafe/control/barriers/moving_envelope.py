"""Barriers between robot spheres and the envelopes of objects that move: h = F(p) - 1, h_t.

A moving object (a slid laptop, a hand) is trusted only within its speed bound v_bar [m/s]: it
may move in any direction at up to v_bar. Its envelope (``envelope``'s rows) is the perceived
object grown by what it can move until the map's next update (``control.certifier.live_filter``);
each row also carries the object's own rate. For a translation of the object by velocity v,
the gauge changes at dF/dt = -d . v (d = dF/dp at the sphere), so the worst case within the bound
is

    h_t = -v_bar ||d||,   and the row is   d^T J_a u >= -alpha(h) + v_bar ||d||:

the sphere keeps ahead of the worst-case motion of the envelope's boundary, so the next update's
envelope (grown from a later view) starts clear of it to first order. The bound: h_t >=
-v_bar * Lipschitz (``envelope``'s bound on ||d||). Parameters: the envelope kind's columns
and ``SPEED`` (v_bar).

Such a row can ask even u = 0 to move (b > 0): closer than v_bar / alpha' to the envelope the
sphere must retreat (speed and separation monitoring in the spirit of ISO/TS 15066). The filter
then keeps the discrete-time speed cap inside its QP (``certifier.filter_problem``). When no
command retreats fast enough (the object may be faster than the robot), ``outpaced`` gives the
same rows with v_bar = 0: the grown envelopes alone, which hold the object until the map's next
update (``live_filter`` reports the step as ``outpaced``). A robot sphere already inside such an
envelope is led out of it (soft rows), not held "no deeper": with every sphere inside a hand's
envelope held, only u = 0 may satisfy them all, and the arm would wait while the hand comes on.
Only from a fresh view: a stale map's envelopes (every object grown at its bound) hold as
before, so a map that has not been seen for long stops the arm rather than lead it blind.
"""

from __future__ import annotations

import copy
import dataclasses
from typing import NamedTuple

import numpy as np

from semsafe.compiled import kernel
from semsafe.control.barriers.constraint_set import ConstraintSet
from semsafe.control.barriers.envelope import LIPSCHITZ, EnvelopeBarriers, envelope_bound, envelope_row
from semsafe.control.barriers.kind import register_rows

SPEED = LIPSCHITZ + 2
"""The column of the moving envelope kind's parameters holding the speed bound v_bar [m/s]."""


class MovingEnvelopeRows(NamedTuple):
    """The moving envelope kind's token; its parameters: the envelope kind's and ``SPEED``."""


@kernel(inline="always")
def moving_envelope_row(params, i, xa, ya, za, xb, yb, zb):
    """(h, d, -v_bar ||d||) of row i at the sphere centre p_a [m] (module doc)."""
    h, d0, d1, d2, _ = envelope_row(params, i, xa, ya, za, xb, yb, zb)
    return h, d0, d1, d2, -params[i, SPEED] * np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@kernel(inline="always")
def moving_envelope_bound(params, i, xa, ya, za, xb, yb, zb):
    """(the envelope's h_lb and Lipschitz bound, -v_bar * Lipschitz, not exact) (module doc)."""
    h_lb, lipschitz, _, exact = envelope_bound(params, i, xa, ya, za, xb, yb, zb)
    return h_lb, lipschitz, -params[i, SPEED] * lipschitz, exact


register_rows(MovingEnvelopeRows, moving_envelope_row, moving_envelope_bound)


class MovingEnvelopeBarriers(EnvelopeBarriers):
    """Envelope rows of moving objects, each with its speed bound ``speeds`` (m,) [m/s]."""

    token = MovingEnvelopeRows()

    def __init__(self, sphere_indices, envelopes, barriers, class_k, speeds, sideways=None) -> None:
        self.speeds = np.asarray(speeds, float).reshape(len(barriers))
        if not (np.isfinite(self.speeds).all() and (self.speeds >= 0.0).all()):
            raise ValueError(f"speed bounds must be finite and non-negative, got {self.speeds}")
        super().__init__(sphere_indices, envelopes, barriers, class_k, sideways)

    def extra_columns(self, params: np.ndarray) -> np.ndarray:
        """The envelope columns and SPEED."""
        return np.column_stack([params, self.speeds])


def outpaced(constraints: ConstraintSet, lead_out: bool = True) -> ConstraintSet:
    """The same rows with every moving row's speed bound 0 and, with ``lead_out`` (a fresh
    view), the objects that may move led out of, never held "no deeper" (module doc)."""
    kinds, moving = [], set()
    for kind in constraints.kinds:
        if isinstance(kind, MovingEnvelopeBarriers):
            moving.update(b.obj for b, speed in zip(kind.barriers, kind.speeds, strict=True) if speed > 0.0)
            kind = copy.copy(kind)
            params = kind.table.params.copy()
            params[:, SPEED] = 0.0
            kind.table = kind.table._replace(params=params)
        kinds.append(kind)
    led_out = frozenset(moving if lead_out else ())
    return dataclasses.replace(constraints, kinds=kinds, led_out_objects=led_out)
