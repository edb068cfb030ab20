"""Ground-truth motion of a scene object: piecewise-linear rigid motion and presence in time.

A scene file may give an object (``world.scene``)::

    motion:                                   # waypoints, t strictly increasing, t >= 0
      - {t: 0.0, offset: [0, 0, 0]}           # offset [m] of every part from its t = 0 pose,
      - {t: 4.0, offset: [0, -0.3, 0], yaw: 0.3}   # yaw [rad] about the vertical through the
                                              # pivot (the mean of the parts' centres at t = 0)
    present: [3.0, 10.0]                      # on the table only for t in [3.0, 10.0) s

Between waypoints offset and yaw are linear in t; before the first waypoint the first holds,
after the last the last. A part at p_0 with rotation R_0 at t = 0 is at time t at

    p(t) = pivot + offset(t) + R_z(yaw(t)) (p_0 - pivot),   R(t) = R_z(yaw(t)) R_0,

and every point of the object moves at the velocity v(t) = offset'(t) + yaw'(t) e_z x (p -
pivot - offset(t)). This is the simulator's truth (the filter never reads it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semsafe.geometry.shapes.primitives import Primitive


def yaw_matrix(yaw: float) -> np.ndarray:
    """R_z(yaw) (3, 3)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class ObjectMotion:
    """An object's rigid motion and presence (module doc).

    Attributes:
        times: Waypoint times (K,) [s], strictly increasing (K >= 1), or empty: at rest.
        offsets: Offsets (K, 3) [m] from the t = 0 pose.
        yaws: Yaw angles (K,) [rad] about the vertical through ``pivot``.
        pivot: The rotation's pivot (3,) [m]: the mean of the parts' centres at t = 0.
        present: The interval [t_on, t_off) [s] the object is in the scene.
    """

    times: np.ndarray
    offsets: np.ndarray
    yaws: np.ndarray
    pivot: np.ndarray
    present: tuple[float, float] = (0.0, np.inf)

    @property
    def moves(self) -> bool:
        """Whether the object's pose changes at some time."""
        return bool(len(self.times)) and bool(np.ptp(self.offsets, axis=0).any() or np.ptp(self.yaws))

    @property
    def dynamic(self) -> bool:
        """Whether it moves, appears or leaves."""
        return self.moves or self.present != (0.0, np.inf)

    def is_present(self, t: float) -> bool:
        """Whether the object is in the scene at time t [s]."""
        return self.present[0] <= t < self.present[1]

    def presence(self, times: np.ndarray) -> np.ndarray:
        """Whether the object is in the scene at each of times (T,) [s]: bool (T,)."""
        times = np.asarray(times, dtype=float)
        return (self.present[0] <= times) & (times < self.present[1])

    def pose(self, t: float) -> tuple[np.ndarray, float]:
        """(offset (3,) [m], yaw [rad]) at time t [s]."""
        pose = self.poses(np.array([t], dtype=float))[0]
        return pose[:3], float(pose[3])

    def poses(self, times: np.ndarray) -> np.ndarray:
        """Rows (offset_x, offset_y, offset_z [m], yaw [rad]) (T, 4) at times (T,) [s]. Times
        with the same pose give bit-identical rows (interpolation between equal waypoints)."""
        times = np.asarray(times, dtype=float)
        if not len(self.times):
            return np.zeros((len(times), 4))
        values = np.column_stack([self.offsets, self.yaws])
        return np.column_stack([np.interp(times, self.times, values[:, k]) for k in range(4)])

    def top_speed(self, radius: float) -> float:
        """The fastest any point within ``radius`` [m] of the pivot moves [m/s]: the largest
        |offset'| + |yaw'| radius over the segments (module doc)."""
        if len(self.times) < 2:
            return 0.0
        dt = np.diff(self.times)
        linear = np.linalg.norm(np.diff(self.offsets, axis=0), axis=1) / dt
        return float((linear + np.abs(np.diff(self.yaws)) / dt * radius).max())

    def transform(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(R (3, 3), shift (3,)) with x(t) = R x_0 + shift for every point x_0 of the object."""
        offset, yaw = self.pose(t)
        R = yaw_matrix(yaw)
        return R, self.pivot + offset - R @ self.pivot

    def moved(self, part: Primitive, t: float) -> Primitive:
        """``part`` (its t = 0 pose) where it is at time t [s]."""
        R, shift = self.transform(t)
        return Primitive(part.shape, part.size, R @ part.position + shift, R @ part.rotation)


def at_rest(pivot: np.ndarray) -> ObjectMotion:
    """The motion of an object that stays where it is, always present."""
    return ObjectMotion(np.zeros(0), np.zeros((0, 3)), np.zeros(0), np.asarray(pivot, float))
