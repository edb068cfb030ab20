"""TransportExpert: the scripted demonstrator of the kitchen tasks (it knows no semantics).

It carries the held object from where it was picked up to a place through four waypoints:
straight up to the carry height z_c = max(z_pick + ``LIFT``, z_approach), across at z_c to
above the place's approach point (``place + approach``), to that point, and in to the place,
at a capped speed, holding the TCP orientation it started with:

    v = clip(k_v (w - p), V_EXPERT),   w_rot = k_w * 1/2 sum_i r_i x r0_i,

with ``w`` the current waypoint (the next one is taken within ``TOL`` of it), ``r_i`` and
``r0_i`` the TCP axes now and at the start. It returns a ``SemsafeEnv`` twist action: the
twist divided by (``V_MAX``, ``W_MAX``), clipped to [-1, 1].
"""

from __future__ import annotations

import numpy as np

from semsafe.gym.env import V_MAX, W_MAX

LIFT = 0.10
"""[m] The carry height is at least this far above the pick position."""
V_EXPERT = 0.15
"""[m/s] The expert's top speed."""
K_V, K_W = 3.0, 2.0
"""[1/s] Position and orientation gains."""
TOL = 0.015
"""[m] A waypoint is passed within this distance."""


class TransportExpert:
    """Lift, carry, set down (module doc).

    Args:
        pick: Where the held object was picked up (3,) [m].
        place: Where it goes (3,) [m].
        approach: Offset of the last leg's start from ``place`` (3,) [m].
        R_start: The TCP orientation to hold (3, 3).
    """

    def __init__(
        self, pick: np.ndarray, place: np.ndarray, approach: np.ndarray, R_start: np.ndarray
    ) -> None:
        pick, place = np.asarray(pick, float), np.asarray(place, float)
        start = place + np.asarray(approach, float)
        z_carry = max(pick[2] + LIFT, start[2])
        self.waypoints = np.array([[*pick[:2], z_carry], [*start[:2], z_carry], start, place])
        self.R_start = np.asarray(R_start, float)
        self.index = 0

    def __call__(self, p_tcp: np.ndarray, R_tcp: np.ndarray) -> np.ndarray:
        """The action (6,) at TCP position ``p_tcp`` (3,) [m] and orientation ``R_tcp`` (3, 3)."""
        last = len(self.waypoints) - 1
        while self.index < last and np.linalg.norm(self.waypoints[self.index] - p_tcp) < TOL:
            self.index += 1
        v = K_V * (self.waypoints[self.index] - p_tcp)
        speed = np.linalg.norm(v)
        if speed > V_EXPERT:
            v *= V_EXPERT / speed
        w = K_W * 0.5 * np.cross(R_tcp.T, self.R_start.T).sum(axis=0)
        return np.clip(np.concatenate([v / V_MAX, w / W_MAX]), -1.0, 1.0)
