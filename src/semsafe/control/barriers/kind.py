"""A barrier kind: the one place that defines the rows of one formula, for every path.

Every row of the filter is a barrier ``h(p_a, p_b) >= 0`` between a robot sphere ``a`` (centre
p_a [m]) and, optionally, a second sphere ``b`` (``other``; -1 for none): a sphere against an
envelope, against the table plane, against another sphere. Its joint-space gradient is

    dh/dq = d^T (J_a - J_b),   d = dh/dp_a = -dh/dp_b  (3,) [h per m],

so a kind gives h and d, and the compiled row pass (``row_pass``) does the rest: the class-K
right-hand side, the chain rule, the broad phase, the reduction, for the common step and the
general path (recovery, the margin band) alike. A kind declares:

* a *table*: a ``typing.NamedTuple`` of arrays, one entry per row, whose fields include
  ``sphere`` and ``other`` (m,) int64;
* a *row function* ``row(table, i, p) -> (h, d_x, d_y, d_z, h_t)`` at sphere centres p (S, 3)
  [m], with h_t a lower bound on h's own rate [1/s] from a moving world (0 for static kinds):
  the condition is d^T (J_a - J_b) u >= -alpha(h) - h_t;
* a *bound function* ``bound(table, i, p) -> (h_lb, lipschitz, h_t_lb, exact)``: a cheap lower
  bound on h, a bound on ||d|| [h per m], a lower bound on h_t, and whether h_lb is h itself.
  The broad phase skips a row that holds on the whole optimum ellipsoid by these bounds, and
  leaves its h as NaN unless ``exact``.

A row with h_t < -alpha(h) asks even u = 0 to move (b > 0): the common step then hands over to
the general path, which solves it exactly; but the discrete-time speed cap scales a solution
toward u = 0 (``certifier.certification``), which keeps only rows with b <= 0 satisfied, so a
moving kind whose rows can ask for more than the cap allows needs the cap inside the QP
(issue 30).

``register_rows(TableClass, row, bound)`` makes a kind known to the pass: its table type then
selects its functions when the pass is compiled (numba's ``overload``), and the pass knows
nothing else of it. Adding a kind is one file: the table, the two kernels, a ``BarrierKind``
subclass that builds the table with its rows' provenance, and the registration.
"""

from __future__ import annotations

from typing import NamedTuple

from numba import types
from numba.extending import overload

from semsafe.control.barriers.barrier import Barrier
from semsafe.control.barriers.class_k import ClassK

_ROW_FUNCTIONS: dict[type, tuple] = {}
"""Table class -> (row kernel, bound kernel) of every registered kind."""


def register_rows(table_class: type, row, bound) -> None:
    """Make the kind whose table is ``table_class`` known to the row pass (module doc)."""
    fields = getattr(table_class, "_fields", ())
    if not ("sphere" in fields and "other" in fields):
        raise TypeError(f"{table_class.__name__} must be a NamedTuple with 'sphere' and 'other' fields")
    _ROW_FUNCTIONS[table_class] = (row, bound)


def _functions_of(table) -> tuple | None:
    """The registered (row, bound) kernels of a numba table type, or None."""
    if isinstance(table, types.BaseNamedTuple):
        return _ROW_FUNCTIONS.get(table.instance_class)
    return None


def barrier_row(table, i, p):
    """(h, d_x, d_y, d_z, h_t) of row i of a registered kind's table (compiled code only)."""
    raise NotImplementedError("barrier_row runs in compiled code only")


def barrier_bound(table, i, p):
    """(h_lb, lipschitz, h_t_lb, exact) of row i of a registered kind's table (compiled only)."""
    raise NotImplementedError("barrier_bound runs in compiled code only")


@overload(barrier_row, inline="always")
def _barrier_row(table, i, p):
    functions = _functions_of(table)
    if functions is not None:
        row = functions[0]
        return lambda table, i, p: row(table, i, p)
    return None


@overload(barrier_bound, inline="always")
def _barrier_bound(table, i, p):
    functions = _functions_of(table)
    if functions is not None:
        bound = functions[1]
        return lambda table, i, p: bound(table, i, p)
    return None


class BarrierKind:
    """Rows of one kind: the packed ``table`` the pass reads, and per row its provenance
    (``barriers``) and class-K function (``class_k``). Subclasses build the three."""

    table: NamedTuple
    barriers: tuple[Barrier, ...]
    class_k: tuple[ClassK, ...]

    def __len__(self) -> int:
        return len(self.barriers)
