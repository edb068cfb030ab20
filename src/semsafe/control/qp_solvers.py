"""QP backends behind one signature, in a registry: ``solve_qp(problem, solver)``.

Backends: ``active-set`` (the filter's default: semsafe's compiled dual active set,
``active_set_qp``, exact, no call overhead; what it does not solve, an infeasible verdict or
its iteration limit, goes to daqp, so a stop rests on daqp's word), ``daqp`` (dual active
set, exact), ``quadprog`` (Goldfarb-Idnani, exact) and ``proxsuite`` (proximal, iterative,
tolerance-bound). Imports are guarded; backend exceptions are wrapped into a failed
``QPSolution``, never leaked into the loop.
"""

from __future__ import annotations

import functools
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from semsafe.control.active_set_qp import INFEASIBLE, OPTIMAL, solve_dense_qp
from semsafe.control.qp_problem import QPProblem
from semsafe.control.row_reduction import optimum_ellipsoid
from semsafe.exceptions import SolverNotInstalledError, UnknownNameError

_BIG = 1e20
QP_TOL = 1e-8
"""Slack below which ``active-set`` counts a (unit-norm) row as violated (daqp's default
primal tolerance is 1e-6; at 1e-10 a recovery QP whose multipliers reach 1e10 was declared
infeasible over a 4.8e-9 violation it could not remove within rounding)."""
QP_MAX_ITER = 1000
"""Iterations after which ``active-set`` gives up (daqp is then asked)."""
log = logging.getLogger(__name__)


@dataclass
class QPSolution:
    """Result of one solve.

    Attributes:
        x: Solution (n,), or None when the solver failed.
        success: Whether an optimal solution was found.
        status: Backend-specific text, e.g. ``optimal``, ``infeasible``, ``error: ...``.
        duals: Multipliers of the inequality rows (m,) when the backend gives them.
        solve_time: Wall time of the backend call [s].
        infeasible: The backend's own verdict (a status code, not its text) that no x
            satisfies the rows and bounds.
    """

    x: np.ndarray | None
    success: bool
    status: str
    duals: np.ndarray | None
    solve_time: float
    infeasible: bool = False


def _solve_daqp(p: QPProblem) -> QPSolution:
    import daqp

    # daqp: blower <= A x <= bupper, with the first n entries the simple bounds.
    bupper = np.concatenate([p.ub, np.full(p.m, _BIG)])
    blower = np.concatenate([p.lb, p.b])
    sense = np.zeros(p.n + p.m, dtype=np.int32)
    t0 = time.perf_counter()
    x, _, exitflag, info = daqp.solve(
        np.ascontiguousarray(p.H),
        np.ascontiguousarray(p.f),
        np.ascontiguousarray(p.G),
        bupper,
        blower,
        sense,
    )
    return _daqp_solution(x, exitflag, info, p.n, time.perf_counter() - t0)


def _daqp_solution(x, exitflag: int, info: dict, n: int, dt: float) -> QPSolution:
    """A ``QPSolution`` from daqp's outputs (n variables, the call's wall time dt [s])."""
    if exitflag == 1:
        lam = np.asarray(info["lam"])
        return QPSolution(np.asarray(x), True, "optimal", -lam[n:], dt)
    status = {
        -1: "infeasible",
        -2: "cycling",
        -3: "unbounded",
        -4: "iteration limit",
        -5: "nonconvex",
        -6: "initial point infeasible",
    }.get(exitflag, f"exitflag {exitflag}")
    return QPSolution(None, False, status, None, dt, infeasible=exitflag == -1)


class DaqpCall:
    """daqp with its bound and sense arrays allocated once, for up to ``m_max`` rows over ``n``
    variables: the filter's lowest-overhead solve (same answers as ``solve_qp(p, "daqp")``).

    ``solve(H, f, G, b, lb, ub)`` takes C-contiguous float arrays (the compiled pass's buffers)
    and, like ``solve_qp``, never raises: a backend exception is a failed solution.
    """

    def __init__(self, n: int, m_max: int) -> None:
        import daqp

        self._solve = daqp.solve
        self._n = n
        self._upper = np.full(n + m_max, _BIG)
        self._lower = np.zeros(n + m_max)
        self._sense = np.zeros(n + m_max, dtype=np.int32)

    def solve(self, H, f, G, b, lb, ub) -> QPSolution:
        n, end = self._n, self._n + b.size
        self._upper[:n] = ub
        self._lower[:n] = lb
        self._lower[n:end] = b
        t0 = time.perf_counter()
        try:
            x, _, exitflag, info = self._solve(
                H, f, G, self._upper[:end], self._lower[:end], self._sense[:end]
            )
        except Exception as exc:
            log.warning("QP backend daqp failed: %s: %s", type(exc).__name__, exc)
            return QPSolution(None, False, f"error: {type(exc).__name__}: {exc}", None, 0.0)
        return _daqp_solution(x, exitflag, info, n, time.perf_counter() - t0)


def _solve_active_set(p: QPProblem) -> QPSolution:
    t0 = time.perf_counter()
    c, L_inv, _ = optimum_ellipsoid(np.ascontiguousarray(p.H, float), np.ascontiguousarray(p.f, float))
    G = np.ascontiguousarray(p.G, float)
    x, status = solve_dense_qp(L_inv, c, G, p.b, p.lb, p.ub, QP_TOL, QP_MAX_ITER)
    solution = active_set_solution(x, status, time.perf_counter() - t0)
    return solution if solution.success else _solve_daqp(p)


def active_set_solution(x: np.ndarray, status: int, dt: float) -> QPSolution:
    """A ``QPSolution`` from ``solve_dense_qp``'s outputs (the call's wall time dt [s])."""
    if status == OPTIMAL:
        return QPSolution(x, True, "optimal", None, dt)
    text = "infeasible" if status == INFEASIBLE else "iteration limit"
    return QPSolution(None, False, text, None, dt, infeasible=status == INFEASIBLE)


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
    qp.init(p.H, p.f, None, None, p.G, p.b, np.full(p.m, _BIG), p.lb, p.ub)
    qp.solve()
    dt = time.perf_counter() - t0
    status = qp.results.info.status
    if status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
        return QPSolution(np.array(qp.results.x), True, "optimal", -np.array(qp.results.z), dt)
    infeasible = status == proxsuite.proxqp.QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE
    return QPSolution(None, False, str(status), None, dt, infeasible=infeasible)


SOLVERS: dict[str, tuple[str, Callable[[QPProblem], QPSolution]]] = {
    "active-set": ("semsafe", _solve_active_set),
    "daqp": ("daqp", _solve_daqp),
    "quadprog": ("quadprog", _solve_quadprog),
    "proxsuite": ("proxsuite", _solve_proxsuite),
}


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


def solve_qp(problem: QPProblem, solver: str = "daqp") -> QPSolution:
    """Solve with the named backend; any backend exception becomes a failed solution."""
    check_solver(solver)
    try:
        return SOLVERS[solver][1](problem)
    except Exception as exc:
        log.warning("QP backend %s failed: %s: %s", solver, type(exc).__name__, exc)
        return QPSolution(None, False, f"error: {type(exc).__name__}: {exc}", None, 0.0)
