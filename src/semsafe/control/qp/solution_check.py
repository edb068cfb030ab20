"""Checking the QP's solution against its rows and bounds, and finding what is active, compiled.

For u (n,), hard rows G u >= b (k, n) and bounds lb <= u <= ub: the slacks s = G u - b,
u - lb and ub - u; the worst of them (0 when nothing is violated); the rows and joint limits
active at u (slack below ``active_tol``); and ||u||_1 for the discrete-time speed cap.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from semsafe.compiled import kernel


class SolutionCheck(NamedTuple):
    """What ``check_solution`` finds: the ``worst`` slack (0 when nothing is violated), whether
    u is ``finite``, the active barrier rows ``on_rows`` (row indices), the active ``on_lower``
    and ``on_upper`` joint limits (joint indices) and ``l1`` = ||u||_1 [rad/s]."""

    worst: float
    finite: bool
    on_rows: np.ndarray
    on_lower: np.ndarray
    on_upper: np.ndarray
    l1: float


@kernel
def check_solution(u, G, b, lb, ub, keep, active_tol):
    """The ``SolutionCheck`` of u (n,) against rows G u >= b (k, n) that are the rows
    ``keep`` (k,) of the filter, and bounds lb, ub (n,)."""
    n, k = u.size, b.size
    worst = 0.0
    finite = True
    l1 = 0.0
    rows = np.empty(k, np.int64)
    lower = np.empty(n, np.int64)
    upper = np.empty(n, np.int64)
    n_rows = n_lower = n_upper = 0
    for i in range(k):
        s = -b[i]
        for j in range(n):
            s += G[i, j] * u[j]
        worst = min(worst, s)
        if s < active_tol:
            rows[n_rows] = keep[i]
            n_rows += 1
    for j in range(n):
        finite = finite and np.isfinite(u[j])
        lo, hi = u[j] - lb[j], ub[j] - u[j]
        worst = min(worst, lo, hi)
        if lo < active_tol:
            lower[n_lower] = j
            n_lower += 1
        if hi < active_tol:
            upper[n_upper] = j
            n_upper += 1
        l1 += abs(u[j])
    return SolutionCheck(worst, finite, rows[:n_rows], lower[:n_lower], upper[:n_upper], l1)
