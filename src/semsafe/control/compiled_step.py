"""The numeric part of a filter step that violates nothing, in two compiled calls.

After MuJoCo has placed the arm (``Kinematics.place``), one call computes the sphere and TCP
kinematics (``robots.kinematics.point_kinematics``), the QP's cost, bounds and optimum
ellipsoid (``qp_setup.cost_and_bounds``) and the reduced barrier rows (``fused_rows``). It
hands the step over to the general path (returns ``NEEDS_GENERAL_PATH``) when u = 0 is outside
the joint bounds or a computed row is violated. A second call, ``solved_step``, solves the
reduced QP with the compiled active-set solver and checks the solution (timed apart: the QP's
time); only the result is left to Python.
"""

from __future__ import annotations

from numba import njit

from semsafe.control.active_set_qp import solve_dense_qp
from semsafe.control.fused_rows import NEEDS_GENERAL_PATH, fused_pass
from semsafe.control.qp_setup import cost_and_bounds
from semsafe.control.solution_check import check_solution
from semsafe.robots.kinematics import point_kinematics


@njit(cache=True)
def prepared_step(kinematics_args, q, u_cmd, cost_args, R_des, row_args, h_out, keep, rows, rhs):
    """(k rows kept or NEEDS_GENERAL_PATH, rows skipped, H, f, lb, ub, c, L_inv, r, p_all,
    J_all, R_tcp, J_tcp, anchors): see the module doc.

    ``kinematics_args`` are ``Kinematics.point_kinematics_args``; ``cost_args`` the settings of
    ``cost_and_bounds``; ``row_args`` the tables of ``FusedRows`` and inv_dt;
    ``h_out``, ``keep``, ``rows``, ``rhs`` its buffers.
    """
    p_all, J_all, R_tcp, J_tcp, anchors = point_kinematics(*kinematics_args)
    H, f, lb, ub, c, L_inv, r = cost_and_bounds(q, u_cmd, R_des, R_tcp, J_tcp[3:], cost_args)
    k, skipped = NEEDS_GENERAL_PATH, 0
    if lb.max() <= 0.0 <= ub.min():
        kind, sa, sb, offset, gains, exponents, packed, lipschitz, inv_dt = row_args
        k, skipped = fused_pass(
            p_all[:-1], J_all[:-1], kind, sa, sb, offset, gains, exponents, packed, lipschitz,
            lb, ub, c, L_inv, r, inv_dt, h_out, keep, rows, rhs,
        )  # fmt: skip
    return k, skipped, H, f, lb, ub, c, L_inv, r, p_all, J_all, R_tcp, J_tcp, anchors


@njit(cache=True)
def solved_step(L_inv, c, rows, rhs, k, lb, ub, keep, tol, max_iter, active_tol):
    """The reduced QP of the first k rows of the buffers (``rows``, ``rhs``, ``keep``) solved by
    ``active_set_qp`` and its solution checked (``solution_check``): (x, solver status, worst
    slack, x finite, active rows, active lower and upper limits, ||x||_1)."""
    G, b = rows[:k], rhs[:k]
    x, status = solve_dense_qp(L_inv, c, G, b, lb, ub, tol, max_iter)
    return (x, status, *check_solution(x, G, b, lb, ub, keep[:k], active_tol))
