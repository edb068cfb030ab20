"""The margin that keeps ground-truth constraints satisfied *between* filter samples.

Why it holds. The filter holds u constant over a control period dt. Every Cartesian barrier
of semsafe is a convex function of the point(s) it watches (a superquadric gauge with
eps <= 2, a point-to-point distance, a half-space), so its linearisation underestimates it:
h(p + d) >= h(p) + grad h . d. The discrete-time condition enforced at a sample,

    grad h . J u >= -alpha(h),   with  alpha(h) dt <= h   (alpha capped at h / dt),

then keeps h >= (1 - t alpha/h) h >= 0 on the whole *straight* path p + t J u, t in [0, dt].
The true path bends: with constant joint rates every point of a serial arm accelerates at
most ||p''|| <= 2 (sum_j |u_j|)^2 R (R: the largest joint-axis-to-point distance), so it
stays within  dev = (sum_j |u_j|)^2 R dt^2  of the straight path. semsafe fixes the
deviation budget ``delta_dt`` [m] and caps ``sum_j |u_j| <= sqrt(delta_dt / R) / dt`` by scaling
u (scaling a feasible u toward 0 keeps every barrier row satisfied when all h >= 0). Every
envelope is grown by ``cartesian = delta_dt + delta_track`` [m] (twice that for sphere pairs,
both ends move), where ``delta_track`` covers the lag of the simulated/real velocity loop.
Joint limits are linear in q, so the discrete condition is exact for them; they keep
``joint_margin`` [rad] for tracking.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semsafe.exceptions import InvalidInputError


@dataclass(frozen=True)
class DiscreteMargin:
    """Deviation budget and tracking allowance; see the module docstring.

    Attributes:
        delta_dt: Allowed deviation from the straight path within one period [m].
        delta_track: Allowance for velocity-tracking error of the low-level loop [m].
        joint_margin: Distance kept from the joint position limits [rad].
    """

    delta_dt: float = 0.010
    delta_track: float = 0.003
    joint_margin: float = 0.01

    def __post_init__(self) -> None:
        for name in ("delta_dt", "delta_track", "joint_margin"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise InvalidInputError(f"{name} must be non-negative and finite, got {value}")
        if self.delta_dt <= 0:
            raise InvalidInputError("delta_dt must be positive (it bounds the joint speed)")

    @property
    def cartesian(self) -> float:
        """Growth [m] of every sphere-vs-obstacle envelope and the table."""
        return self.delta_dt + self.delta_track

    @property
    def pair(self) -> float:
        """Clearance [m] kept between self-collision sphere pairs (both ends move)."""
        return 2.0 * self.cartesian

    def l1_speed_cap(self, dt: float, reach: float) -> float:
        """Cap [rad/s] on sum_j |u_j| so that the path deviates at most ``delta_dt``."""
        return float(np.sqrt(self.delta_dt / reach) / dt)
