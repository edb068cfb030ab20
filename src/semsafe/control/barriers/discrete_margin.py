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

A tighter bound at the state (``path_deviation``, for a chain of hinges listed base to tip). With
a = |u|, A_<j = sum_{i<j} a_i, A_>=j = sum_{i>=j} a_i over the joints upstream of a point p, o_j
joint j's anchor and r_j = ||p - o_j||, differentiating p' = sum_j u_j z_j x (p - o_j) gives

    ||p''|| <= sum_j a_j (2 A_<j r_j + sum_{i>=j} a_i r_i),

and r_i grows at most at sum_{l>=i} a_l r_l <= A_>=i M e^(A t) (M: the largest r_l at t = 0,
A = A_>=1), so within the period r_i <= r_i(0) + dt A_>=i M e^(A dt). The path then deviates at
most dt^2 / 2 max ||p''||, homogeneous of degree >= 2 in u: scaling u by
sqrt(delta_dt / deviation) keeps it within ``delta_dt``. The distal joints' short arms make
this 2-2.4 times the L1 cap's speed in the kitchen's deepest recoveries (at R = 1.3 m, the
cap's 10 mm is 1.8-2.2 mm by this bound).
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

    def path_deviation(
        self, points: np.ndarray, anchors: np.ndarray, upstream: np.ndarray, u: np.ndarray, dt: float
    ) -> float:
        """Bound [m] on how far any point (P, 3) [m] strays within dt [s] from its straight
        path under constant rates u (n,) [rad/s] of a chain of hinges (anchors (n, 3) [m], base
        to tip; ``upstream`` (P, n): 1 where joint j moves point p), by the module doc's bound."""
        a = np.abs(u)
        r = np.linalg.norm(points[:, None, :] - anchors[None, :, :], axis=2) * upstream
        a_up = a * upstream
        after = np.cumsum(a_up[:, ::-1], axis=1)[:, ::-1]  # A_>=j per point
        before = (np.cumsum(a) - a) * upstream  # A_<j (a chain: joints before an upstream one are)
        grow = r.max(axis=1) * np.exp(after[:, 0] * dt)
        r_bar = (r + dt * after * grow[:, None]) * upstream
        tail = np.cumsum((a * r_bar)[:, ::-1], axis=1)[:, ::-1]  # sum_{i>=j} a_i r_bar_i
        acc = (a_up * (2.0 * before * r_bar + tail)).sum(axis=1)
        return float(0.5 * dt**2 * acc.max(initial=0.0))
