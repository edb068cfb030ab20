"""A barrier kind: the one place that defines the rows of one formula, for every path.

Every row of the filter is a barrier ``h(p_a, p_b) >= 0`` between a robot sphere ``a`` (centre
p_a [m]) and, optionally, a second sphere ``b`` (``other``; -1 for none): a sphere against an
envelope, against the table plane, against another sphere. Its joint-space gradient is

    dh/dq = d^T (J_a - J_b),   d = dh/dp_a = -dh/dp_b  (3,) [h per m],

so a kind gives h and d, and the compiled row pass (``row_pass``) does the rest: the class-K
right-hand side, the chain rule, the broad phase, the reduction, for the common step and the
general path (recovery, the margin band) alike. A kind declares:

* a *token*: an empty ``typing.NamedTuple`` class, the kind's identity in compiled code;
* its *packed parameter table*: a ``BarrierTable`` (the token, the rows' spheres ``sphere`` and
  ``other`` (m,) and their parameters ``params`` (m, width), columns of the kind's choosing);
* a *row function* ``row(params, i, xa, ya, za, xb, yb, zb) -> (h, d_x, d_y, d_z, h_t)`` at
  the centres p_a, p_b [m] of the row's spheres (zeros for no second sphere), with h_t a lower
  bound on h's own rate [1/s] from a moving world (0 for static kinds): the condition is
  d^T (J_a - J_b) u >= -alpha(h) - h_t;
* a *bound function* ``bound(params, i, xa, ya, za, xb, yb, zb) -> (h_lb, lipschitz, h_t_lb,
  exact)``: a cheap lower bound on h, a bound on ||d|| [h per m], a lower bound on h_t, and
  whether h_lb is h itself. The broad phase skips a row that holds on the whole optimum
  ellipsoid by these bounds, and leaves its h as NaN unless ``exact``.

The pass reads a table's arrays once per kind and hands the kind's functions its parameters and
the two centres as numbers: an array handed to an inlined function, or read from a tuple, inside
the row loop costs reference counts on every row (measured: a quarter of the pass's time).

A row with h_t < -alpha(h) asks even u = 0 to move (b > 0): the common step then hands over
to the general path, which solves it exactly; but the discrete-time speed cap scales a solution
toward u = 0 (``certifier.certification``), which keeps only rows with b <= 0 satisfied, so a
moving kind's rows (``moving_envelope``) are solved with the cap inside the QP
(``certifier.filter_problem``).

``register_rows(Token, row, bound)`` makes a kind known to the pass: its token's type then
selects its functions when the pass is compiled (numba's ``overload``), and the pass knows
nothing else of it. Adding a kind is one file: the token, the two kernels, a ``BarrierKind``
subclass that builds its table with its rows' provenance, and the registration.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import types
from numba.extending import overload

from semsafe.control.barriers.barrier import Barrier
from semsafe.control.barriers.class_k import ClassK

_ROW_FUNCTIONS: dict[type, tuple] = {}
"""Token class -> (row kernel, bound kernel) of every registered kind."""


class BarrierTable(NamedTuple):
    """The packed parameter table of one kind's m rows (module doc): the kind's token, the
    spheres ``sphere`` and ``other`` (m,) int64 (-1: no second sphere) and the parameters
    ``params`` (m, width) float64."""

    kind: NamedTuple
    sphere: np.ndarray
    other: np.ndarray
    params: np.ndarray


def barrier_table(token: NamedTuple, sphere, other, params) -> BarrierTable:
    """A ``BarrierTable`` with its arrays of the types the pass reads, checked."""
    if type(token) not in _ROW_FUNCTIONS:
        raise TypeError(f"{type(token).__name__} is not a registered barrier kind (register_rows)")
    sphere = np.ascontiguousarray(sphere, dtype=np.int64).reshape(-1)
    other = np.ascontiguousarray(other, dtype=np.int64).reshape(-1)
    params = np.ascontiguousarray(params, dtype=float)
    params = (
        params.reshape(sphere.size, -1) if sphere.size else params.reshape(0, max(params.shape[-1:] or [0]))
    )
    if other.size != sphere.size:
        raise ValueError(f"sphere and other must have equal lengths, got {sphere.size} and {other.size}")
    return BarrierTable(token, sphere, other, params)


def register_rows(token_class: type, row, bound) -> None:
    """Make the kind of token ``token_class`` known to the row pass (module doc)."""
    if getattr(token_class, "_fields", None) != ():
        raise TypeError(f"{token_class.__name__} must be an empty NamedTuple class (the kind's token)")
    _ROW_FUNCTIONS[token_class] = (row, bound)


def _functions_of(token) -> tuple | None:
    """The registered (row, bound) kernels of a numba token type, or None."""
    if isinstance(token, types.BaseNamedTuple):
        return _ROW_FUNCTIONS.get(token.instance_class)
    return None


def barrier_row(token, params, i, xa, ya, za, xb, yb, zb):
    """(h, d_x, d_y, d_z, h_t) of row i of a registered kind (compiled code only)."""
    raise NotImplementedError("barrier_row runs in compiled code only")


def barrier_bound(token, params, i, xa, ya, za, xb, yb, zb):
    """(h_lb, lipschitz, h_t_lb, exact) of row i of a registered kind (compiled code only)."""
    raise NotImplementedError("barrier_bound runs in compiled code only")


def _selector(slot: int):
    """The overload that calls a registered kind's row (slot 0) or bound (slot 1) function."""

    def select(token, params, i, xa, ya, za, xb, yb, zb):
        functions = _functions_of(token)
        if functions is None:
            return None
        function = functions[slot]
        return lambda token, params, i, xa, ya, za, xb, yb, zb: function(params, i, xa, ya, za, xb, yb, zb)

    return select


overload(barrier_row, inline="always")(_selector(0))
overload(barrier_bound, inline="always")(_selector(1))


class BarrierKind:
    """Rows of one kind: the packed ``table`` the pass reads, and per row its provenance
    (``barriers``) and class-K function (``class_k``). Subclasses build the three."""

    table: BarrierTable
    barriers: tuple[Barrier, ...]
    class_k: tuple[ClassK, ...]

    def __len__(self) -> int:
        return len(self.barriers)
