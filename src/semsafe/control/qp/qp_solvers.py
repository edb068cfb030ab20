"""QP backends behind one signature, in a registry: ``solve_qp(problem, solver)``.

Backends: ``active-set`` (the filter's default: semsafe's compiled dual active set,
``active_set_qp``, exact, no call overhead; what it does not solve, an infeasible verdict or
its iteration limit, goes to daqp, the referee, so a stop rests on daqp's word), ``daqp`` (dual
active set, exact), ``quadprog`` (Goldfarb-Idnani, exact) and ``proxsuite`` (proximal,
iterative, tolerance-bound). Imports are guarded; backend exceptions are wrapped into a failed
``QPSolution``, never leaked into the loop. ``make_backend`` gives an object whose
``solve(H, f, G, b, lb, ub)`` the filter calls without building a ``QPProblem``.
"""

from __future__ import annotations

import functools
import logging
import time
from collections.abc import Callable

import numpy as np

from semsafe.control.qp.active_set_qp import OPTIMAL, solve_dense_qp
from semsafe.control.qp.daqp_adapter import BIG, DaqpAdapter
from semsafe.control.qp.qp_problem import QPProblem
from semsafe.control.qp.qp_solution import QPSolution, failed
from semsafe.control.qp.row_reduction import optimum_ellipsoid
from semsafe.exceptions import SolverNotInstalledError, UnknownNameError

QP_TOL = 1e-8
"""Slack below which ``active-set`` counts a (unit-norm) row as violated (daqp's default
primal tolerance is 1e-6; at 1e-10 a recovery QP whose multipliers reach 1e10 was declared
infeasible over a 4.8e-9 violation it could not remove within rounding)."""
QP_MAX_ITER = 1000
"""Iterations after which ``active-set`` gives up (daqp is then asked)."""
log = logging.getLogger(__name__)


class ActiveSetBackend:
    """The compiled active-set solver, with daqp as its referee (module doc)."""

    def __init__(self, n: int = 0, m_max: int = 0) -> None:
        self.referee = DaqpAdapter(n, m_max)

    def solve(self, H, f, G, b, lb, ub) -> QPSolution:
        t0 = time.perf_counter()
        H, f, G = (np.ascontiguousarray(a, dtype=float) for a in (H, f, G))
        c, L_inv, _ = optimum_ellipsoid(H, f)
        x, status = solve_dense_qp(L_inv, c, G, b, lb, ub, QP_TOL, QP_MAX_ITER)
        return self.settle(x, status, time.perf_counter() - t0, H, f, G, b, lb, ub)

    def settle(self, x, status: int, solve_time: float, H, f, G, b, lb, ub) -> QPSolution:
        """The compiled solver's answer (x, ``active_set_qp`` status) if it is an optimum,
        else daqp's on the same QP: the one rule by which an answer is taken."""
        if status == OPTIMAL:
            return QPSolution(x, True, "optimal", None, solve_time)
        return self.referee.solve(H, f, G, b, lb, ub)


class _FunctionBackend:
    """A backend that is one function of a ``QPProblem``."""

    def __init__(self, solve: Callable[[QPProblem], QPSolution]) -> None:
        self._solve = solve

    def solve(self, H, f, G, b, lb, ub) -> QPSolution:
        return self._solve(QPProblem(H, f, G, b, lb, ub))


def _solve_quadprog(p: QPProblem) -> QPSolution:
    import quadprog

    eye = np.eye(p.n)
    c_mat = np.vstack([p.G, eye, -eye]).T
    c_vec = np.concatenate([p.b, p.lb, -p.ub])
    t0 = time.perf_counter()
    try:
        x, _, _, _, lagr, _ = quadprog.solve_qp(p.H, -p.f, c_mat, c_vec, 0)
    except ValueError as exc:  # quadprog's only signal; H is positive definite here, so the
        # one ValueError it can raise is "constraints are inconsistent, no solution"
        return QPSolution(None, False, f"infeasible: {exc}", None, time.perf_counter() - t0, infeasible=True)
    return QPSolution(np.asarray(x), True, "optimal", np.asarray(lagr[: p.m]), time.perf_counter() - t0)


def _solve_proxsuite(p: QPProblem) -> QPSolution:
    import proxsuite

    qp = proxsuite.proxqp.dense.QP(p.n, 0, p.m, True)
    qp.settings.eps_abs = 1e-9
    # Without the duality-gap test proxsuite stops on primal and dual residuals alone, and a
    # variable held at its bound can end 1e-5 off the optimum (seen on a 7-variable box QP).
    qp.settings.check_duality_gap = True
    qp.settings.eps_duality_gap_abs = 1e-9
    qp.settings.max_iter = 10_000
    t0 = time.perf_counter()
    qp.init(p.H, p.f, None, None, p.G, p.b, np.full(p.m, BIG), p.lb, p.ub)
    qp.solve()
    dt = time.perf_counter() - t0
    status = qp.results.info.status
    if status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
        return QPSolution(np.array(qp.results.x), True, "optimal", -np.array(qp.results.z), dt)
    infeasible = status == proxsuite.proxqp.QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE
    return QPSolution(None, False, str(status), None, dt, infeasible=infeasible)


SOLVERS: dict[str, tuple[str, Callable[[int, int], object]]] = {
    "active-set": ("semsafe", ActiveSetBackend),
    "daqp": ("daqp", DaqpAdapter),
    "quadprog": ("quadprog", lambda n, m: _FunctionBackend(_solve_quadprog)),
    "proxsuite": ("proxsuite", lambda n, m: _FunctionBackend(_solve_proxsuite)),
}
"""Backend name -> (the package it needs, a factory of (n, m_max))."""


@functools.cache
def installed_solvers() -> tuple[str, ...]:
    """Names of the backends whose packages are installed."""
    import importlib.util

    return tuple(name for name, (module, _) in SOLVERS.items() if importlib.util.find_spec(module))


def check_solver(name: str) -> None:
    """Raise a clear error if ``name`` is unknown or its package is missing."""
    if name not in SOLVERS:
        raise UnknownNameError("QP solver", name, tuple(SOLVERS))
    if name not in installed_solvers():
        raise SolverNotInstalledError(
            f"QP solver {name!r} needs the package {SOLVERS[name][0]!r}: pip install 'semsafe[solvers]'"
        )


def make_backend(name: str, n: int = 0, m_max: int = 0):
    """The backend ``name`` for QPs of n variables and up to m_max rows (it may grow)."""
    check_solver(name)
    return SOLVERS[name][1](n, m_max)


def solve_with(backend, name: str, problem: QPProblem) -> QPSolution:
    """``backend.solve`` (the backend ``name``, from ``make_backend``) on ``problem``; any
    backend exception becomes a failed solution."""
    p = problem
    try:
        return backend.solve(p.H, p.f, p.G, p.b, p.lb, p.ub)
    except Exception as exc:
        log.warning("QP backend %s failed: %s: %s", name, type(exc).__name__, exc)
        return failed(exc)


def solve_qp(problem: QPProblem, solver: str = "daqp") -> QPSolution:
    """Solve with the named backend; any backend exception becomes a failed solution."""
    return solve_with(make_backend(solver, problem.n, problem.m), solver, problem)
