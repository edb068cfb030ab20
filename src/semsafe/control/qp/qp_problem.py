"""The filter's quadratic program, built separately from its solution so it can be inspected.

minimise    1/2 u^T H u + f^T u
subject to  lb <= u <= ub                (joint velocity bounds, n)
            G u >= b                     (barrier rows, m)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class QPProblem:
    """A dense QP over n variables with m inequality rows ``G u >= b`` and box bounds.

    Attributes:
        H: Positive definite cost matrix (n, n).
        f: Cost vector (n,).
        G: Constraint rows (m, n).
        b: Lower bounds of the rows (m,).
        lb, ub: Variable bounds (n,).
    """

    H: np.ndarray
    f: np.ndarray
    G: np.ndarray
    b: np.ndarray
    lb: np.ndarray
    ub: np.ndarray

    @property
    def n(self) -> int:
        """Number of variables."""
        return self.f.size

    @property
    def m(self) -> int:
        """Number of inequality rows (bounds excluded)."""
        return self.b.size

    def violation(self, u: np.ndarray) -> float:
        """Largest constraint violation of ``u`` (0 when feasible)."""
        worst = 0.0
        if self.m:
            worst = max(worst, float(np.max(self.b - self.G @ u)))
        return max(worst, float(np.max(self.lb - u)), float(np.max(u - self.ub)))
