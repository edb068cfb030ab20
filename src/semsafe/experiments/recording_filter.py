"""RecordingFilter: a SafetyFilter that keeps every step's answer, for experiments' plots."""

from __future__ import annotations

import numpy as np

from semsafe.control.certifier.safety_filter import FilterResult, SafetyFilter


class RecordingFilter:
    """Wraps a ``SafetyFilter``: ``step`` answers as it does and appends (q, result) to ``log``."""

    def __init__(self, filt: SafetyFilter) -> None:
        self.filt = filt
        self.log: list[tuple[np.ndarray, FilterResult]] = []

    def step(self, q: np.ndarray, u_cmd: np.ndarray) -> FilterResult:
        result = self.filt.step(q, u_cmd)
        self.log.append((np.asarray(q, float).copy(), result))
        return result

    def __getattr__(self, name: str):
        return getattr(self.filt, name)
