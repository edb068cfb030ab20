"""A filter step that violates nothing, in one compiled call.

After MuJoCo has placed the arm (``Kinematics.place``), ``certified_step`` computes the sphere
and TCP kinematics (``robots.kinematics.point_kinematics``), the QP's cost, bounds and optimum
ellipsoid (``qp_setup.cost_and_bounds``), the reduced barrier rows (``fused_rows``), solves the
reduced QP with the compiled active-set solver (``active_set_qp``) and checks the solution
(``solution_check``). Only the solution and its check come back to Python (a returned array
costs about half a microsecond to hand over); the cost and bounds are copied into buffers for
a backend that has to take over.

The call hands the step over to the general path (k = ``NEEDS_GENERAL_PATH``) when u = 0 is
outside the joint bounds or a computed row is violated, and leaves the QP unsolved (status
``NOT_SOLVED``) when it has more than ``max_rows`` rows: Python then recomputes what it needs.
"""

from __future__ import annotations

import numpy as np

from semsafe.compiled import kernel
from semsafe.control.active_set_qp import OPTIMAL, solve_dense_qp
from semsafe.control.fused_rows import NEEDS_GENERAL_PATH, fused_pass
from semsafe.control.qp_setup import cost_and_bounds
from semsafe.control.solution_check import check_solution
from semsafe.robots.kinematics import point_kinematics

NOT_SOLVED = 0
"""Solver status of a step whose QP the call did not solve (beside ``active_set_qp``'s)."""


@kernel
def certified_step(kinematics_args, q, u_cmd, cost_args, R_des, row_args, row_buffers, cost_buffers, qp_args):
    """(k rows kept or NEEDS_GENERAL_PATH, rows skipped, solver status, x (n,) [rad/s], worst
    slack, x finite, active rows, active lower and upper limits, ||x||_1): see the module doc.

    ``kinematics_args`` are ``Kinematics.point_kinematics_args``; ``cost_args`` the settings of
    ``cost_and_bounds``; ``row_args`` the tables of ``FusedRows`` and inv_dt; ``row_buffers``
    its (h, keep, rows, rhs); ``cost_buffers`` (H (n, n), f, lb, ub (n,)) receive the cost and
    bounds; ``qp_args`` = (tol, max_iter, active_tol, max_rows).
    """
    p_all, J_all, R_tcp, J_tcp, _ = point_kinematics(*kinematics_args)
    H, f, lb, ub, c, L_inv, r = cost_and_bounds(q, u_cmd, R_des, R_tcp, J_tcp[3:], cost_args)
    H_out, f_out, lb_out, ub_out = cost_buffers
    H_out[:] = H
    f_out[:] = f
    lb_out[:] = lb
    ub_out[:] = ub
    h_out, keep, rows, rhs = row_buffers
    k, skipped = NEEDS_GENERAL_PATH, 0
    if lb.max() <= 0.0 <= ub.min():
        kind, sa, sb, offset, gains, exponents, packed, lipschitz, inv_dt = row_args
        k, skipped = fused_pass(
            p_all[:-1], J_all[:-1], kind, sa, sb, offset, gains, exponents, packed, lipschitz,
            lb, ub, c, L_inv, r, inv_dt, h_out, keep, rows, rhs,
        )  # fmt: skip
    tol, max_iter, active_tol, max_rows = qp_args
    x, status = np.zeros(q.size), NOT_SOLVED
    if 0 <= k <= max_rows:
        x, status = solve_dense_qp(L_inv, c, rows[:k], rhs[:k], lb, ub, tol, max_iter)
    m = k if status == OPTIMAL else 0  # the check of an unsolved step is not read
    return (k, skipped, status, x, *check_solution(x, rows[:m], rhs[:m], lb, ub, keep[:m], active_tol))
