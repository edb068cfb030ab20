"""What a filter carries from one step to the next (besides its recovery's memory).

The latched orientation R_des (3, 3) of the rotation cost, and whether the last step stopped
or recovered: a stop (a warning) and a recovery (info) are logged on their first step only, not
on every step of them (at 1 kHz that would flood the log). A filter whose stops another answers
(``LiveFilter``'s inner filters: a stop of the moving rows that the outpaced fallback answers
sends a command, not u = 0) has ``log_stops`` False; the one that answers logs its own.
"""

from __future__ import annotations

import logging

import numpy as np

log = logging.getLogger(__name__)


class LoopState:
    """The filter's memory across steps (module doc)."""

    def __init__(self) -> None:
        self.log_stops = True
        """Whether a stop is logged (module doc)."""
        self.R_des: np.ndarray | None = None
        """The TCP orientation the rotation cost holds (3, 3), or None until latched."""
        self.was_recovering = False
        self.was_stopped = False

    def forget_steps(self) -> None:
        """As if no step had run yet (R_des kept)."""
        self.was_recovering = self.was_stopped = False

    def stopped(self, status: str, detail: str) -> None:
        """Note a stop; its first step after a moving one is logged."""
        if self.log_stops and not self.was_stopped:
            log.warning("%s: %s; sending u = 0", status, detail)
        self.was_stopped = True

    def moved(self, recovering: str | None) -> None:
        """Note a step that sent a certified command, ``recovering`` from what (or None); the
        first step of a recovery is logged at info level (``-v``): runs count their recovering
        steps and report them once (``semsafe eval``'s summary lines)."""
        if recovering is not None and not self.was_recovering:
            log.info("unsafe state: %s; leaving by the fastest route the hard constraints allow", recovering)
        self.was_recovering = recovering is not None
        self.was_stopped = False
