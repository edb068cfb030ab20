"""QPSolution: what every QP backend returns, whatever it is."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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


def failed(exc: Exception) -> QPSolution:
    """The failed solution that wraps a backend's exception (never leaked into the loop)."""
    return QPSolution(None, False, f"error: {type(exc).__name__}: {exc}", None, 0.0)
