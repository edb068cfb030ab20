"""TransportExpert: the scripted demonstrator of the kitchen tasks (it knows no semantics).

It carries the held object to a place along the place's approach direction a = approach /
|approach| (default: from above), as a velocity field of the held object's position p alone,
so that a policy cloned from it can learn it from p and the target (no hidden phase). With
r = p - place split into s = r . a (how far out along the approach) and e = r - s a (off the
approach line):

    s_des = |approach| clip(|e| / E_BLEND, 0, 1)          (stand off while off the line)
    v     = k_v (s_des - s) a  -  k_v gate e,   gate = clip(1 - |s_des - s| / S_GATE, 0, 1)

capped at ``V_EXPERT``: it first moves out to the stand-off distance (lifts, for a place
approached from above), then across to the approach line, then in. The orientation it started
with is held, w = k_w 1/2 sum_i r_i x r0_i (r_i, r0_i the TCP axes now and at the start). It
returns a ``SemsafeEnv`` twist action: the twist divided by (``V_MAX``, ``W_MAX``), clipped to
[-1, 1].
"""

from __future__ import annotations

import numpy as np

from semsafe.gym.env import V_MAX, W_MAX

V_EXPERT = 0.15
"""[m/s] The expert's top speed."""
K_V, K_W = 3.0, 2.0
"""[1/s] Position and orientation gains."""
E_BLEND = 0.05
"""[m] Within this distance of the approach line the stand-off shrinks to zero."""
S_GATE = 0.05
"""[m] Sideways motion starts as the stand-off error falls below this."""


class TransportExpert:
    """The approach field (module doc).

    Args:
        place: Where the held object goes (3,) [m].
        approach: Offset of the approach's start from ``place`` (3,) [m], non-zero.
        R_start: The TCP orientation to hold (3, 3).
    """

    def __init__(self, place: np.ndarray, approach: np.ndarray, R_start: np.ndarray) -> None:
        self.place = np.asarray(place, float)
        approach = np.asarray(approach, float)
        self.stand_off = float(np.linalg.norm(approach))
        self.axis = approach / self.stand_off
        self.R_start = np.asarray(R_start, float)

    def __call__(self, p: np.ndarray, R_tcp: np.ndarray) -> np.ndarray:
        """The action (6,) with the held object at ``p`` (3,) [m] and TCP orientation ``R_tcp``."""
        r = np.asarray(p, float) - self.place
        s = float(r @ self.axis)
        e = r - s * self.axis
        s_des = self.stand_off * min(1.0, float(np.linalg.norm(e)) / E_BLEND)
        gate = float(np.clip(1.0 - abs(s_des - s) / S_GATE, 0.0, 1.0))
        v = K_V * ((s_des - s) * self.axis - gate * e)
        speed = np.linalg.norm(v)
        if speed > V_EXPERT:
            v *= V_EXPERT / speed
        w = K_W * 0.5 * np.cross(R_tcp.T, self.R_start.T).sum(axis=0)
        return np.clip(np.concatenate([v / V_MAX, w / W_MAX]), -1.0, 1.0)
