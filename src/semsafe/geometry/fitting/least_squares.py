"""The least-squares problem of the superquadric fit and its bounded, robust solver.

Residuals of x = (centre (3), rotation vector (3), log scales (3), eps1, eps2) on a cloud
(N, 3) [m]: the Taubin distances of the points (``fitting.residuals.taubin_distances``), or for a
plate the distances to its prism (``plate_distance``, given the camera positions), then
three size-prior residuals w(N) a_i, w = SIZE_PRIOR sqrt(N / PRIOR_POINTS) so that the prior
keeps its weight against the data whatever the number of points (see
``fitting.single_fit``). Their soft-L1 cost

    C(x) = sum_i s^2 rho(r_i^2 / s^2),    rho(z) = 2 (sqrt(1 + z) - 1),

is minimised over lower <= x <= upper by iteratively reweighted Gauss-Newton steps with
Marquardt damping:

    (J^T W J + lambda diag(J^T W J)) dx = -J^T W r,    W = diag(1 / sqrt(1 + r_i^2 / s^2)),

over the variables not held at a bound by the descent direction, the trial point clipped to
the bounds, accepted when C decreases (lambda / 3), else rejected (lambda * 4). The loop is
compiled: ``scipy.optimize.least_squares`` solves the same problem, but for 11 parameters and
a few hundred points its per-iteration machinery costs more than the residuals and Jacobian.

Jacobians: ``exact=True`` uses the analytic ``taubin_jacobian``; ``exact=False`` uses
``taubin_jacobian_fixed_norm`` for screening starts, with the Taubin distances left uncapped
inside as that Jacobian assumes (its stationary point is biased by O(sigma^2), so final fits
use the exact one; screening with the exact Jacobian and capped distances did worse on the
benchmark, ``docs/benchmarks/superquadric_fit.md``). Plates use forward differences
(``plate_jacobian``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semsafe.compiled import kernel
from semsafe.geometry.fitting.plate_distance import plate_distances, plate_jacobian
from semsafe.geometry.fitting.residuals import (
    taubin_distances,
    taubin_jacobian,
    taubin_jacobian_fixed_norm,
)

N_PARAMS = 11
SIZE_PRIOR = 0.1
PRIOR_POINTS = 300


@dataclass(frozen=True)
class LeastSquaresResult:
    """Solution ``x`` (11,), its robust ``cost`` and the number of Jacobian evaluations."""

    x: np.ndarray
    cost: float
    iterations: int


@kernel
def soft_l1_cost(r: np.ndarray, f_scale: float) -> float:
    """C = sum s^2 rho(r^2 / s^2) with rho(z) = 2 (sqrt(1 + z) - 1)."""
    return 2.0 * f_scale * f_scale * np.sum(np.sqrt(1.0 + (r / f_scale) ** 2) - 1.0)


@kernel
def _prior_weight(n: int) -> float:
    """SIZE_PRIOR for PRIOR_POINTS points, growing as sqrt(n): the prior keeps its weight
    against the data on a small cloud (a screening subsample, a small part of a union)."""
    return SIZE_PRIOR * np.sqrt(n / PRIOR_POINTS)


@kernel
def distances(x: np.ndarray, cloud: np.ndarray, plate: bool, viewpoints: np.ndarray) -> np.ndarray:
    """Residual distances (N,) [m] of ``cloud``: Taubin, or to a ``plate`` seen from
    ``viewpoints`` (C, 3) [m] (``plate_distance``)."""
    return plate_distances(x, cloud, viewpoints) if plate else taubin_distances(x, cloud)


@kernel
def residuals(
    x: np.ndarray, cloud: np.ndarray, plate: bool, viewpoints: np.ndarray, exact: bool
) -> np.ndarray:
    """``distances`` of ``cloud`` (N,) [m], then the size prior w(N) * a (3,) [m]; for
    screening (not ``exact``) the Taubin distances are not capped inside, as their Jacobian."""
    prior = _prior_weight(cloud.shape[0]) * np.exp(x[6:9])
    if plate or exact:
        return np.concatenate((distances(x, cloud, plate, viewpoints), prior))
    return np.concatenate((taubin_distances(x, cloud, False), prior))


@kernel
def jacobian(
    x: np.ndarray, cloud: np.ndarray, exact: bool, plate: bool, viewpoints: np.ndarray, r: np.ndarray
) -> np.ndarray:
    """Jacobian (N + 3, 11) of ``residuals`` r (N + 3,) at x, exact or fixed-norm (module doc)."""
    n = cloud.shape[0]
    J = np.zeros((n + 3, N_PARAMS))
    if plate:
        J[:n] = plate_jacobian(x, cloud, viewpoints, r[:n])
    else:
        J[:n] = taubin_jacobian(x, cloud) if exact else taubin_jacobian_fixed_norm(x, cloud)
    for k in range(3):
        J[n + k, 6 + k] = _prior_weight(n) * np.exp(x[6 + k])
    return J


def solve(
    x0: np.ndarray,
    cloud: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    f_scale: float,
    max_iterations: int,
    exact: bool = True,
    rtol: float = 1e-4,
    plate: bool = False,
    viewpoints: np.ndarray | None = None,
) -> LeastSquaresResult:
    """Minimise the soft-L1 cost of ``residuals(x, cloud)`` within the bounds (module doc).

    Stops after ``max_iterations`` Jacobians, or when an accepted step lowers the cost by less
    than ``rtol`` relative, or when the damping exceeds 1e10 (no descent left).
    """
    x, cost, iterations = _solve(
        np.asarray(x0, dtype=float),
        np.ascontiguousarray(cloud, dtype=float),
        np.asarray(lower, dtype=float),
        np.asarray(upper, dtype=float),
        float(f_scale),
        int(max_iterations),
        bool(exact),
        float(rtol),
        bool(plate),
        np.zeros((0, 3)) if viewpoints is None else np.ascontiguousarray(viewpoints, dtype=float),
    )
    return LeastSquaresResult(x, cost, iterations)


@kernel
def _solve(x0, cloud, lower, upper, f_scale, max_iterations, exact, rtol, plate, viewpoints):
    x = np.minimum(np.maximum(x0, lower), upper)
    r = residuals(x, cloud, plate, viewpoints, exact)
    cost = soft_l1_cost(r, f_scale)
    lam = 1e-3
    iterations = 0
    while iterations < max_iterations and lam < 1e10:
        J = jacobian(x, cloud, exact, plate, viewpoints, r)
        iterations += 1
        w = 1.0 / np.sqrt(1.0 + (r / f_scale) ** 2)
        JtW = J.T * w
        A = JtW @ J
        g = JtW @ r
        # Variables held at a bound by the descent direction -g stay fixed this iteration, and
        # so do those the residuals do not depend on (a plate's eps1).
        held = ((x <= lower) & (g > 0)) | ((x >= upper) & (g < 0))
        free = np.flatnonzero(~held & (np.diag(A) > 0.0))
        A_free = A[free][:, free]
        g_free = g[free]
        diag = np.maximum(np.diag(A_free), 1e-12)
        converged = False
        accepted = False
        while lam < 1e10:
            step = np.zeros_like(x)
            step[free] = np.linalg.solve(A_free + lam * np.diag(diag), -g_free)
            trial = np.minimum(np.maximum(x + step, lower), upper)
            r_trial = residuals(trial, cloud, plate, viewpoints, exact)
            cost_trial = soft_l1_cost(r_trial, f_scale)
            if np.isfinite(cost_trial) and cost_trial < cost:
                converged = cost - cost_trial <= rtol * cost
                x, r, cost = trial, r_trial, cost_trial
                lam = max(lam / 3.0, 1e-9)
                accepted = True
                break
            lam *= 4.0
        if not accepted or converged:
            break
    return x, cost, iterations
