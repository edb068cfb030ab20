"""ConstraintSet: every barrier kind of the filter, each row with its class-K function."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from semsafe.control.barriers.barrier import Barrier
from semsafe.control.barriers.class_k import ClassK
from semsafe.control.barriers.fixed_spheres import FixedOverlap
from semsafe.control.barriers.kind import BarrierKind
from semsafe.control.barriers.row_pass import RowArgs, all_rows
from semsafe.robots.kinematics import KinematicsState


@dataclass
class ConstraintSet:
    """Barrier kinds, each row with the class-K function of its condition dh/dt >= -alpha(h).

    Attributes:
        kinds: Barrier kinds (``kind``), evaluated in order; rows are concatenated.
        barriers: Provenance of every row.
        class_k: The class-K function of every row, aligned with ``barriers``.
    """

    kinds: list[BarrierKind]
    fixed_overlaps: tuple[FixedOverlap, ...] = ()
    """Rows left out that no joint can satisfy (``fixed_spheres``): reported, not certified."""
    caution_weight: float = 1.0
    """The weight w in (0, 1] that scaled the class-K function of every caution row
    (``FilterGains.caution_weight``): a recovery's rows use the function unscaled."""
    led_out_objects: frozenset[str] = frozenset()
    """Objects whose violated rows a step only leads out of (soft rows), never holds at "no
    deeper": in an outpaced step, the objects that may move (``moving_envelope.outpaced``)."""
    barriers: tuple[Barrier, ...] = field(init=False)
    class_k: tuple[ClassK, ...] = field(init=False)

    def __post_init__(self) -> None:
        if not 0.0 < self.caution_weight <= 1.0:
            raise ValueError(f"caution_weight must lie in (0, 1], got {self.caution_weight}")
        self.barriers = tuple(b for kind in self.kinds for b in kind.barriers)
        self.class_k = tuple(k for kind in self.kinds for k in kind.class_k)
        self.gains = np.array([k.gain for k in self.class_k], float)
        """Gain of every row's class-K function (m,)."""
        self.exponents = np.array([k.exponent for k in self.class_k], float)
        """Exponent of every row's class-K function (m,)."""
        caution = np.array([b.caution for b in self.barriers], bool)
        self.recovery_gains = np.where(caution, self.gains / self.caution_weight, self.gains)
        """The gains (m,) of a recovery step: caution rows' unscaled (``Recovery``'s module doc)."""
        self.has_caution = bool(caution.any())
        """Whether some row is a caution row (a recovery then has gains of its own)."""
        self.tables = tuple(kind.table for kind in self.kinds)
        """Every kind's parameter table, in row order (what the row pass reads)."""
        self.led_out = np.array([b.obj in self.led_out_objects for b in self.barriers], bool)
        """Mask (m,) of the rows of ``led_out_objects``."""

    def __len__(self) -> int:
        return len(self.barriers)

    def kind(self, kind_class: type[BarrierKind]) -> list[tuple[int, BarrierKind]]:
        """(first row, kind) of every kind of class ``kind_class``."""
        first, found = 0, []
        for kind in self.kinds:
            if isinstance(kind, kind_class):
                found.append((first, kind))
            first += len(kind)
        return found

    def row_args(self, dt: float) -> RowArgs:
        """The tables and class-K functions the row pass reads, for the period dt [s]."""
        return RowArgs(self.tables, self.gains, self.exponents, 1.0 / dt)

    def rows(
        self, state: KinematicsState, dt: float, recovering: bool = False
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """h (m,), dh/dq (m, n) and the right-hand sides b (m,) of every row at ``state``, for
        the period dt [s] (``row_pass.all_rows``), with a recovery's gains if ``recovering``."""
        n = state.q.size
        if not self.tables:
            return np.zeros(0), np.zeros((0, n)), np.zeros(0)
        gains = self.recovery_gains if recovering else self.gains
        return all_rows(self.tables, state.p_spheres, state.J_spheres, gains, self.exponents, 1.0 / dt)

    def evaluate(self, state: KinematicsState) -> tuple[np.ndarray, np.ndarray]:
        """h (m,) and dh/dq (m, n) of every row."""
        h, G, _ = self.rows(state, 1.0)
        return h, G
