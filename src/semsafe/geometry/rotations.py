"""Rotations, in one place: roll-pitch-yaw and MuJoCo quaternions to and from matrices, and the
rotation vector (the matrix logarithm) that the rotation cost measures errors with.

Conventions: a rotation matrix R (3, 3) has the rotated frame's axes as columns (R maps local
to world); roll-pitch-yaw [rad] is URDF's, R = Rz(yaw) Ry(pitch) Rx(roll); a quaternion is
MuJoCo's (w, x, y, z).
"""

from __future__ import annotations

import mujoco
import numpy as np

from semsafe.compiled import kernel


def rpy_to_matrix(rpy: np.ndarray) -> np.ndarray:
    """Rotation from roll-pitch-yaw [rad]: ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (URDF convention)."""
    r, p, y = np.asarray(rpy, dtype=float)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_to_rpy(R: np.ndarray) -> np.ndarray:
    """Roll-pitch-yaw [rad] of a rotation, the inverse of ``rpy_to_matrix`` (R = Rz Ry Rx)."""
    pitch = float(np.arcsin(np.clip(-R[2, 0], -1.0, 1.0)))
    if abs(R[2, 0]) < 1.0 - 1e-12:
        return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])
    return np.array([0.0, pitch, np.arctan2(-R[0, 1], R[1, 1])])  # gimbal lock: roll folded into yaw


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """MuJoCo's quaternion (w, x, y, z) of a rotation matrix."""
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.asarray(R, float).reshape(9))
    return quat


@kernel
def rotation_log(R: np.ndarray) -> np.ndarray:
    """log(R)^v: the rotation vector (3,) [rad] of a rotation matrix, stable near 0 and pi."""
    cos = min(1.0, max(-1.0, (R[0, 0] + R[1, 1] + R[2, 2] - 1.0) / 2.0))
    angle = np.arccos(cos)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-6:
        return 0.5 * w
    if np.pi - angle < 1e-4:
        # Near pi: axis from the symmetric part, sign from w.
        diag = np.array([R[0, 0], R[1, 1], R[2, 2]])
        axis = np.sqrt(np.maximum((diag + 1.0) / 2.0, 0.0))
        k = int(np.argmax(axis))
        axis = R[:, k].copy()
        axis[k] += 1.0
        axis /= 2.0 * np.sqrt(max((diag[k] + 1.0) / 2.0, 0.0))
        axis /= np.linalg.norm(axis)
        if np.dot(axis, w) < 0:
            axis = -axis
        return angle * axis
    return angle / (2.0 * np.sin(angle)) * w
