"""A filter step that violates nothing, in one compiled call.

After MuJoCo has placed the arm (``Kinematics.place``), ``certified_step`` computes the sphere
and TCP kinematics (``robots.kinematics.point_kinematics``), the QP's cost, bounds and optimum
ellipsoid (``qp_setup.cost_and_bounds``), the reduced barrier rows (``barriers.row_pass``),
solves the reduced QP with the compiled active-set solver (``qp.active_set_qp``) and checks
the solution (``qp.solution_check``). Only the solution and its check come back to Python (a
returned array costs about half a microsecond to hand over); the cost and bounds are copied
into buffers for a backend that has to take over.

The call hands the step over to the general path (k = ``NEEDS_GENERAL_PATH``) when u = 0 is
outside the joint bounds or a computed row is violated, and leaves the QP unsolved (status
``NOT_SOLVED``) when it has more than ``max_rows`` rows: Python then recomputes what it needs.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from semsafe.compiled import kernel
from semsafe.control.barriers.row_pass import NEEDS_GENERAL_PATH, Ellipsoid, RowArgs, RowBuffers, reduced_rows
from semsafe.control.certifier.qp_setup import CostSettings, cost_and_bounds
from semsafe.control.qp.active_set_qp import OPTIMAL, solve_dense_qp
from semsafe.control.qp.solution_check import check_solution
from semsafe.robots.kinematics import PointKinematicsArgs, point_kinematics

NOT_SOLVED = 0
"""Solver status of a step whose QP the call did not solve (beside ``active_set_qp``'s)."""


class CostBuffers(NamedTuple):
    """Where the call leaves the QP's cost ``H`` (n, n), ``f`` (n,) and bounds ``lb``, ``ub``
    (n,) [rad/s], for a backend that takes the QP over."""

    H: np.ndarray
    f: np.ndarray
    lb: np.ndarray
    ub: np.ndarray


class SolverSettings(NamedTuple):
    """The compiled solver's slack ``tol``, ``max_iter``, the ``active_tol`` of the check and
    ``max_rows``: a QP with more rows is left to another backend (-1: every QP is)."""

    tol: float
    max_iter: int
    active_tol: float
    max_rows: int


class StepArgs(NamedTuple):
    """What ``certified_step`` reads besides the state, fixed when a filter is built."""

    kinematics: PointKinematicsArgs
    cost: CostSettings
    rows: RowArgs
    row_buffers: RowBuffers
    cost_buffers: CostBuffers
    solver: SolverSettings


@kernel
def certified_step(args, q, u_cmd, R_des):
    """(k, skipped, status, x, *check) at q (n,) [rad] for u_cmd (n,) [rad/s], with the
    latched orientation R_des (3, 3) and the ``StepArgs`` (module doc): the rows kept k (or
    ``NEEDS_GENERAL_PATH``), the rows the broad phase left NaN, the solver status, the solution
    x (n,) [rad/s] and the six fields of its ``SolutionCheck`` (meaningful when the status is
    ``OPTIMAL``). Flat, not named: handing a named tuple back to Python costs about 1.3 us."""
    p_all, J_all, R_tcp, J_tcp, _ = point_kinematics(*args.kinematics)
    H, f, lb, ub, c, L_inv, r = cost_and_bounds(q, u_cmd, R_des, R_tcp, J_tcp[3:], args.cost)
    H_out, f_out, lb_out, ub_out = args.cost_buffers
    H_out[:] = H
    f_out[:] = f
    lb_out[:] = lb
    ub_out[:] = ub
    k, skipped = NEEDS_GENERAL_PATH, 0
    if lb.max() <= 0.0 <= ub.min():
        ellipsoid = Ellipsoid(lb, ub, c, L_inv, r)
        k, skipped = reduced_rows(p_all[:-1], J_all[:-1], args.rows, ellipsoid, args.row_buffers)
    tol, max_iter, active_tol, max_rows = args.solver
    _, keep, rows, rhs = args.row_buffers
    x, status = np.zeros(q.size), NOT_SOLVED
    if 0 <= k <= max_rows:
        x, status = solve_dense_qp(L_inv, c, rows[:k], rhs[:k], lb, ub, tol, max_iter)
    m = k if status == OPTIMAL else 0  # the check of an unsolved step is not read
    worst, finite, on_rows, on_lower, on_upper, l1 = check_solution(
        x, rows[:m], rhs[:m], lb, ub, keep[:m], active_tol
    )
    return k, skipped, status, x, worst, finite, on_rows, on_lower, on_upper, l1
