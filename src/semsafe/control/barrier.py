"""Barrier provenance and the interface of a group of barriers evaluated in one call."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from semsafe.control.class_k import ClassK
from semsafe.robots.kinematics import KinematicsState

KINDS = ("semantic", "environment", "self", "table")


@dataclass(frozen=True)
class Barrier:
    """Where one barrier row comes from.

    Attributes:
        kind: One of ``KINDS``.
        name: Unique readable name, e.g. ``semantic/laptop/above/part0/held_0``.
        obj: The scene object involved, if any.
        relation: The unsafe relation, for semantic barriers.
        caution: Whether the object asks for caution (scaled class-K function).
    """

    kind: str
    name: str
    obj: str | None = None
    relation: str | None = None
    caution: bool = False


class BarrierGroup(ABC):
    """Barriers ``h_i(q) >= 0`` of one kind, evaluated together.

    ``compute`` returns ``h`` (m,) and its gradient ``dh/dq`` (m, n) at a kinematic state.
    Each row has a class-K function (``class_k``, aligned with ``barriers``).
    """

    barriers: tuple[Barrier, ...]
    class_k: tuple[ClassK, ...]

    @abstractmethod
    def compute(self, state: KinematicsState) -> tuple[np.ndarray, np.ndarray]:
        """Values (m,) and joint-space gradients (m, n)."""

    def warm_up(self) -> None:  # noqa: B027 (an optional hook, not abstract)
        """Compile the kernels ``compute`` may call only in some states (default: none)."""

    def __len__(self) -> int:
        return len(self.barriers)
