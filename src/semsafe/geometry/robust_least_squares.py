"""Bounded, robust Levenberg-Marquardt for small dense problems (the superquadric fit).

Minimises the soft-L1 cost of residuals r(x) (N,) over x (n,) with lower <= x <= upper,

    C(x) = sum_i s^2 rho(r_i^2 / s^2),    rho(z) = 2 (sqrt(1 + z) - 1),

by iteratively reweighted Gauss-Newton steps with Marquardt damping:

    (J^T W J + lambda diag(J^T W J)) dx = -J^T W r,    W = diag(1 / sqrt(1 + r_i^2 / s^2)),

over the variables not held at a bound by the descent direction, the trial point clipped to
the bounds, accepted when C decreases (lambda / 3), else rejected
(lambda * 4). ``scipy.optimize.least_squares`` solves the same problem, but for 11 parameters
and a few hundred points its per-iteration machinery costs more than the compiled residual and
Jacobian: whole fits of 2,000 points took 20-35 ms with it and 13-21 ms with this solver, at
the same Chamfer distances (``benchmarks/superquadric_fit.py``), against a budget of 20 ms.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LeastSquaresResult:
    """Solution ``x`` (n,), its robust ``cost`` and the number of Jacobian evaluations."""

    x: np.ndarray
    cost: float
    iterations: int


def soft_l1_cost(r: np.ndarray, f_scale: float) -> float:
    """C = sum s^2 rho(r^2 / s^2) with rho(z) = 2 (sqrt(1 + z) - 1)."""
    return float(2.0 * f_scale**2 * np.sum(np.sqrt(1.0 + (r / f_scale) ** 2) - 1.0))


def robust_least_squares(
    residual: Callable[[np.ndarray, np.ndarray], np.ndarray],
    jacobian: Callable[[np.ndarray, np.ndarray], np.ndarray],
    x0: np.ndarray,
    data: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    f_scale: float,
    max_iterations: int,
    rtol: float = 1e-4,
) -> LeastSquaresResult:
    """Minimise the soft-L1 cost of ``residual(x, data)`` within the bounds (module doc).

    Stops after ``max_iterations`` Jacobians, or when an accepted step lowers the cost by less
    than ``rtol`` relative, or when the damping exceeds 1e10 (no descent left).
    """
    x = np.clip(np.asarray(x0, dtype=float), lower, upper)
    r = residual(x, data)
    cost = soft_l1_cost(r, f_scale)
    lam = 1e-3
    iterations = 0
    while iterations < max_iterations and lam < 1e10:
        J = jacobian(x, data)
        iterations += 1
        w = 1.0 / np.sqrt(1.0 + (r / f_scale) ** 2)
        JtW = J.T * w
        A = JtW @ J
        g = JtW @ r
        # Variables held at a bound by the descent direction -g stay fixed this iteration.
        free = ~(((x <= lower) & (g > 0)) | ((x >= upper) & (g < 0)))
        A, g = A[np.ix_(free, free)], g[free]
        diag = np.maximum(np.diag(A), 1e-12)
        while lam < 1e10:
            try:
                step = np.zeros_like(x)
                step[free] = np.linalg.solve(A + lam * np.diag(diag), -g)
            except np.linalg.LinAlgError:
                lam *= 4.0
                continue
            trial = np.clip(x + step, lower, upper)
            r_trial = residual(trial, data)
            cost_trial = soft_l1_cost(r_trial, f_scale)
            if np.isfinite(cost_trial) and cost_trial < cost:
                converged = cost - cost_trial <= rtol * cost
                x, r, cost = trial, r_trial, cost_trial
                lam = max(lam / 3.0, 1e-9)
                break
            lam *= 4.0
        else:
            break
        if converged:
            break
    return LeastSquaresResult(x, cost, iterations)
