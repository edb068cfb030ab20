"""daqp (a dual active-set solver, exact) behind semsafe's ``QPSolution``: the one daqp call.

daqp solves  blower <= A x <= bupper  with the first n entries the simple bounds; the rows
G x >= b become  b <= G x <= BIG.
"""

from __future__ import annotations

import logging
import time

import numpy as np

from semsafe.control.qp.qp_solution import QPSolution, failed

BIG = 1e20
"""daqp's stand-in for an infinite upper bound of a row."""
EXITFLAGS = {
    -1: "infeasible",
    -2: "cycling",
    -3: "unbounded",
    -4: "iteration limit",
    -5: "nonconvex",
    -6: "initial point infeasible",
}
log = logging.getLogger(__name__)


class DaqpAdapter:
    """daqp with its bound and sense arrays allocated once for up to ``m_max`` rows over ``n``
    variables (grown when a problem has more): the filter's lowest-overhead solve.

    ``solve(H, f, G, b, lb, ub)`` never raises: a backend exception is a failed solution.
    """

    def __init__(self, n: int = 0, m_max: int = 0) -> None:
        import daqp

        self._solve = daqp.solve
        self._size = -1
        self._reserve(n + m_max)

    def _reserve(self, size: int) -> None:
        if size > self._size:
            self._upper = np.full(size, BIG)
            self._lower = np.zeros(size)
            self._sense = np.zeros(size, dtype=np.int32)
            self._size = size

    def solve(self, H, f, G, b, lb, ub) -> QPSolution:
        """min 1/2 x^T H x + f^T x s.t. G x >= b, lb <= x <= ub (arrays of floats)."""
        n, m = f.size, b.size
        end = n + m
        self._reserve(end)
        self._upper[:n] = ub
        self._upper[n:end] = BIG
        self._lower[:n] = lb
        self._lower[n:end] = b
        H, f, G = (np.ascontiguousarray(a, dtype=float) for a in (H, f, G))
        t0 = time.perf_counter()
        try:
            x, _, exitflag, info = self._solve(
                H, f, G, self._upper[:end], self._lower[:end], self._sense[:end]
            )
        except Exception as exc:
            log.warning("QP backend daqp failed: %s: %s", type(exc).__name__, exc)
            return failed(exc)
        elapsed = time.perf_counter() - t0
        if exitflag == 1:
            return QPSolution(np.asarray(x), True, "optimal", -np.asarray(info["lam"])[n:], elapsed)
        status = EXITFLAGS.get(exitflag, f"exitflag {exitflag}")
        return QPSolution(None, False, status, None, elapsed, infeasible=exitflag == -1)
