"""What one filter step returns: its status and its result."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np


class FilterStatus(StrEnum):
    """Outcome of one filter step."""

    OK = "ok"
    """QP solved; u_cert is its solution (possibly speed-scaled, see ``FilterResult.scaled``)."""
    RECOVERING = "recovering"
    """A semantic barrier is violated (h < 0), or a hard row is inside its margin band: u leads
    out as fast as the hard constraints allow (the violated rows relaxed by penalised slacks);
    ``detail`` names the regions and rows."""
    STALE_MAP = "stale map"
    """Solved like ``ok``, but the live map's last view is older than its limit: every envelope
    grows at the objects' speed bound (``live_filter``)."""
    OUTPACED = "outpaced"
    """No command keeps ahead of a moving object at its speed bound: u is certified against the
    grown envelopes alone, which hold the object until the live map's next update
    (``barriers.moving_envelope.outpaced``)."""
    STOP_INFEASIBLE = "stop: infeasible"
    """No u satisfies every row (a barrier is already violated); u = 0."""
    STOP_SOLVER_FAILED = "stop: solver failed"
    """The backend failed or returned an infeasible point; u = 0."""
    STOP_INVALID_INPUT = "stop: invalid input"
    """q or u_cmd was non-finite or of the wrong shape; u = 0."""
    STOP_NONFINITE_BARRIER = "stop: non-finite barrier"
    """A barrier value or gradient was not finite; u = 0."""

    @property
    def stopped(self) -> bool:
        """Whether the filter answered with the stop fallback."""
        return self not in (
            FilterStatus.OK,
            FilterStatus.RECOVERING,
            FilterStatus.STALE_MAP,
            FilterStatus.OUTPACED,
        )


@dataclass
class FilterResult:
    """What one filter step returns.

    Attributes:
        u_cert: Certified joint velocity (n,) [rad/s], always finite.
        status: Outcome, see ``FilterStatus``.
        active_names: Names of the constraints active at the solution; read ``active``.
        h_values: Barrier values as the step computed them (m,), NaN for rows the broad phase
            skipped (``barriers.row_pass``); read ``h`` for every value.
        rows: Number of rows passed to the QP after dropping redundant ones.
        scaled: Whether u was scaled down by the discrete-time speed cap.
        solve_time: QP backend time [s]; NaN when the compiled step solved the QP inside its
            one call (``compiled_step``), which is timed only as a whole (``step_time``).
        step_time: Whole step time (kinematics, barriers, QP) [s].
        detail: Backend status text or the reason of a stop.
        fill_h: Computes every row's value at the step's state (set when ``h_values`` has
            gaps; run on the first read of ``h``, outside the step's time).
        fill_active: Names the active constraints (set by a step that left ``active_names``
            empty; run on the first read of ``active``, outside the step's time).
    """

    u_cert: np.ndarray
    status: FilterStatus
    active_names: tuple[str, ...]
    h_values: np.ndarray
    rows: int
    scaled: bool
    solve_time: float
    step_time: float
    detail: str = ""
    fill_h: Callable[[], np.ndarray] | None = field(default=None, repr=False)
    fill_active: Callable[[], tuple[str, ...]] | None = field(default=None, repr=False)

    @property
    def h(self) -> np.ndarray:
        """Value of every barrier row (m,), aligned with ``SafetyFilter.barrier_names``."""
        if self.fill_h is not None:
            self.h_values, self.fill_h = self.fill_h(), None
        return self.h_values

    @property
    def active(self) -> tuple[str, ...]:
        """Names of the rows and joint limits active at the solution (named on first read)."""
        if self.fill_active is not None:
            self.active_names, self.fill_active = self.fill_active(), None
        return self.active_names
