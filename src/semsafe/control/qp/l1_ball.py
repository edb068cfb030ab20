"""The discrete-time speed cap sum_j |u_j| <= cap as a constraint of a QP, not a scaling after it.

The cap (``barriers.discrete_margin``) bounds the L1 norm of the first n variables u of a QP.
Scaling a solution down to it keeps the direction of the uncapped optimum; with the cap inside,
the QP finds the best command within it. The L1 ball is linear with n more variables t:

    t_j + u_j >= 0,   t_j - u_j >= 0,   -sum_j t_j >= -cap,   0 <= t_j <= max(|lb_j|, |ub_j|)

each t_j costing ``L1_REGULARISATION`` t_j^2, so that t = |u| at the optimum and the cost stays
positive definite: x = (u, the QP's other variables, t).
"""

from __future__ import annotations

import numpy as np

from semsafe.control.qp.qp_problem import QPProblem

L1_REGULARISATION = 1e-6
"""Weight of t_j^2: small against the command's cost (about 1 per (rad/s)^2), enough to make
t = |u| the unique optimum."""


def in_l1_ball(problem: QPProblem, n: int, cap: float) -> QPProblem:
    """``problem`` with sum_j |x_j| <= ``cap`` [rad/s] over its first ``n`` variables (module doc)."""
    size, m = problem.n, problem.m
    H = np.zeros((size + n, size + n))
    H[:size, :size] = problem.H
    H[size:, size:] = 2.0 * L1_REGULARISATION * np.eye(n)
    G = np.zeros((m + 2 * n + 1, size + n))
    G[:m, :size] = problem.G
    eye = np.eye(n)
    G[m : m + n, :n], G[m : m + n, size:] = eye, eye  # t + u >= 0
    G[m + n : m + 2 * n, :n], G[m + n : m + 2 * n, size:] = -eye, eye  # t - u >= 0
    G[-1, size:] = -1.0  # -sum t >= -cap
    b = np.concatenate([problem.b, np.zeros(2 * n), [-cap]])
    t_max = np.maximum(np.abs(problem.lb[:n]), np.abs(problem.ub[:n]))
    return QPProblem(
        H,
        np.concatenate([problem.f, np.zeros(n)]),
        G,
        b,
        np.concatenate([problem.lb, np.zeros(n)]),
        np.concatenate([problem.ub, t_max]),
    )
