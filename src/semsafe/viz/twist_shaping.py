"""TwistShaper: an operator's intent (a target pose, a device's axes) becomes a smooth TCP twist.

A target pose (p*, R*) is followed proportionally,

    v_raw = k_p (p* - p),   w_raw = k_r log(R* R^T)^vee,

each clipped to ``v_max`` [m/s] and ``w_max`` [rad/s]; a device or button twist is taken as
v_raw, w_raw directly. Then, as in the paper's teleoperation interface, the twist is
rate-limited (|dv| <= a_max dt, |dw| <= alpha_max dt) and low-pass filtered,

    v <- v + (dt / tau) (v_limited - v),

with dt the time since the previous call. The result goes to differential IK, then the filter.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from semsafe.exceptions import InvalidInputError


def _clip_norm(x: np.ndarray, limit: float) -> np.ndarray:
    norm = float(np.linalg.norm(x))
    return x * (limit / norm) if norm > limit else x


@dataclass
class TwistShaper:
    """Proportional, rate-limited, low-pass TCP twists (module doc).

    Attributes:
        gain: k_p [1/s]; rot_gain: k_r [1/s].
        v_max: [m/s]; w_max: [rad/s]: largest linear and angular speed asked for.
        a_max: [m/s^2]; alpha_max: [rad/s^2]: largest change of the twist per second.
        tau: Low-pass time constant [s].
    """

    gain: float = 2.0
    rot_gain: float = 1.5
    v_max: float = 0.25
    w_max: float = 0.8
    a_max: float = 1.5
    alpha_max: float = 4.0
    tau: float = 0.1
    _twist: np.ndarray = field(default_factory=lambda: np.zeros(6), init=False, repr=False)
    _t: float | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        values = (self.gain, self.rot_gain, self.v_max, self.w_max, self.a_max, self.alpha_max, self.tau)
        if not all(np.isfinite(v) and v > 0 for v in values):
            raise InvalidInputError("TwistShaper's gains, limits and tau must be positive")

    def follow(
        self, t: float, p: np.ndarray, R: np.ndarray, p_target: np.ndarray, R_target: np.ndarray
    ) -> np.ndarray:
        """The twist (6,) at time ``t`` [s] leading the TCP pose (p, R) to (p_target, R_target)."""
        v = self.gain * (np.asarray(p_target, float) - p)
        w = self.rot_gain * Rotation.from_matrix(np.asarray(R_target) @ np.asarray(R).T).as_rotvec()
        return self.shape(t, np.concatenate([v, w]))

    def shape(self, t: float, raw: np.ndarray) -> np.ndarray:
        """The shaped twist (6,) at time ``t`` [s] for a raw twist (6,) [m/s, rad/s]."""
        raw = np.nan_to_num(np.asarray(raw, float).reshape(6))
        v_goal, w_goal = _clip_norm(raw[:3], self.v_max), _clip_norm(raw[3:], self.w_max)
        dt = 0.0 if self._t is None else max(0.0, t - self._t)
        self._t = t
        v, w = self._twist[:3], self._twist[3:]
        v_step = v + _clip_norm(v_goal - v, self.a_max * dt)
        w_step = w + _clip_norm(w_goal - w, self.alpha_max * dt)
        a = min(1.0, dt / self.tau)
        self._twist = np.concatenate([v + a * (v_step - v), w + a * (w_step - w)])
        return self._twist.copy()
