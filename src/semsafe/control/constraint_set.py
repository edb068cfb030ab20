"""ConstraintSet: every barrier group of the filter with its class-K function per row."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from semsafe.control.barrier import Barrier, BarrierGroup
from semsafe.control.class_k import ClassK
from semsafe.robots.kinematics import KinematicsState


@dataclass
class ConstraintSet:
    """Barrier groups and, per row, the class-K function of its condition dh/dt >= -alpha(h).

    Attributes:
        groups: Barrier groups, evaluated in order; rows are concatenated.
        class_k: One class-K function per group row, aligned with ``barriers``.
    """

    groups: list[BarrierGroup]
    class_k: list[ClassK]
    barriers: tuple[Barrier, ...] = field(init=False)

    def __post_init__(self) -> None:
        self.barriers = tuple(b for g in self.groups for b in g.barriers)
        if len(self.class_k) != len(self.barriers):
            raise ValueError("class_k must give one function per barrier row")
        self._gain = np.array([k.gain for k in self.class_k], float)
        self._exponent = np.array([k.exponent for k in self.class_k], float)
        self._linear = bool(np.all(self._exponent == 1.0))

    def __len__(self) -> int:
        return len(self.barriers)

    def evaluate(self, state: KinematicsState) -> tuple[np.ndarray, np.ndarray]:
        """h (m,) and dh/dq (m, n) of every row."""
        parts = [g.compute(state) for g in self.groups if len(g)]
        if not parts:
            return np.zeros(0), np.zeros((0, state.q.size))
        return np.concatenate([p[0] for p in parts]), np.vstack([p[1] for p in parts])

    def alpha(self, h: np.ndarray) -> np.ndarray:
        """alpha_i(h_i) for every row (m,)."""
        if self._linear:
            return self._gain * h
        return self._gain * np.sign(h) * np.abs(h) ** self._exponent

    def names_of(self, kind: str) -> list[str]:
        """Names of the rows of one kind."""
        return [b.name for b in self.barriers if b.kind == kind]
