"""ConstraintSet: every barrier group of the filter with its class-K function per row."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from semsafe.control.barrier import Barrier, BarrierGroup
from semsafe.control.class_k import ClassK
from semsafe.robots.kinematics import KinematicsState


@dataclass
class ConstraintSet:
    """Barrier groups, each row with the class-K function of its condition dh/dt >= -alpha(h).

    Attributes:
        groups: Barrier groups, evaluated in order; rows are concatenated.
        barriers: Provenance of every row.
        class_k: The class-K function of every row, aligned with ``barriers``.
    """

    groups: list[BarrierGroup]
    barriers: tuple[Barrier, ...] = field(init=False)
    class_k: tuple[ClassK, ...] = field(init=False)

    def __post_init__(self) -> None:
        self.barriers = tuple(b for g in self.groups for b in g.barriers)
        self.class_k = tuple(k for g in self.groups for k in g.class_k)
        self.gains = np.array([k.gain for k in self.class_k], float)
        """Gain of every row's class-K function (m,)."""
        self.exponents = np.array([k.exponent for k in self.class_k], float)
        """Exponent of every row's class-K function (m,)."""

    def __len__(self) -> int:
        return len(self.barriers)

    def warm_up(self) -> None:
        """Compile every group's state-dependent kernels (``BarrierGroup.warm_up``)."""
        for g in self.groups:
            g.warm_up()

    def evaluate(self, state: KinematicsState) -> tuple[np.ndarray, np.ndarray]:
        """h (m,) and dh/dq (m, n) of every row."""
        parts = [g.compute(state) for g in self.groups if len(g)]
        if not parts:
            return np.zeros(0), np.zeros((0, state.q.size))
        return np.concatenate([p[0] for p in parts]), np.vstack([p[1] for p in parts])
