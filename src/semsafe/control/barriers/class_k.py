"""Extended class-K functions alpha(h) of the barrier condition  dh/dt >= -alpha(h).

Each is odd-symmetric (alpha(-h) = -alpha(h)), so a violated barrier (h < 0) demands a
recovery rate. ``caution`` scales a function by a weight w in (0, 1), the paper's behavioural
constraint: the robot may approach a cautious object's boundary only w times as fast.

In the compiled row pass a row's function is its (gain, exponent) pair, evaluated by
``alpha_of`` with the discrete-time cap alpha(h) <= h / dt for h >= 0 (``discrete_margin``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from semsafe.compiled import kernel
from semsafe.exceptions import InvalidInputError


@dataclass(frozen=True)
class ClassK:
    """alpha(h) = gain * sign(h) * |h|^exponent; exponent 1 is the linear function.

    Attributes:
        gain: Steepness [1/s] (for exponent 1), positive.
        exponent: Positive power; the paper's examples are 2 (alpha = h^2) and 1.
    """

    gain: float
    exponent: float = 1.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.gain) and self.gain > 0):
            raise InvalidInputError(f"class-K gain must be positive and finite, got {self.gain}")
        if not (np.isfinite(self.exponent) and self.exponent > 0):
            raise InvalidInputError(f"class-K exponent must be positive, got {self.exponent}")

    def __call__(self, h: np.ndarray) -> np.ndarray:
        h = np.asarray(h, dtype=float)
        if self.exponent == 1.0:
            return self.gain * h
        return self.gain * np.sign(h) * np.abs(h) ** self.exponent

    def caution(self, weight: float) -> ClassK:
        """The same function scaled by ``weight`` in (0, 1): strictly smaller for h > 0."""
        if not (0.0 < weight < 1.0):
            raise InvalidInputError(f"caution weight must lie in (0, 1), got {weight}")
        return ClassK(self.gain * weight, self.exponent)


@kernel(inline="always")
def alpha_of(h, gain, exponent, inv_dt):
    """alpha(h) = gain sign(h) |h|^exponent, capped at h / dt for h >= 0 (increasing in h)."""
    if exponent == 1.0:
        a = gain * h
    else:
        x = abs(h)
        a = gain * np.sign(h) * (math.exp(exponent * math.log(x)) if x > 0.0 else 0.0)
    if h >= 0.0:
        a = min(a, h * inv_dt)
    return a
