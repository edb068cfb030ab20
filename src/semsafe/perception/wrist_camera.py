"""A camera on the wrist: its pose is the robot's TCP pose times the hand-eye transform,

    T_world_camera(t) = T_world_tcp(q(t)) @ X,      X = T_tcp_camera (``semsafe calibrate``),

with q(t) the joint positions [rad] at the frame's time and T_world_tcp from the robot's
kinematics (its MJCF; the FR3's TCP is the Franka Hand's, 0.1034 m past the flange).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace
from functools import lru_cache

import numpy as np

from semsafe.exceptions import FrameError


@lru_cache(maxsize=4)
def _kinematics(robot: str):
    from semsafe.robots.kinematics import Kinematics
    from semsafe.robots.loader import resolve_robot

    return Kinematics(resolve_robot(robot))


def tcp_pose(robot: str, q: np.ndarray) -> np.ndarray:
    """T_world_tcp (4, 4) [m] of ``robot`` (a name or robot file) at joint positions ``q``
    (n,) [rad] (entries beyond the arm's n joints, a gripper's, are ignored)."""
    kin = _kinematics(str(robot))
    return tcp_transform(kin.compute(np.asarray(q, float)[: kin.dof]))


def tcp_transform(state) -> np.ndarray:
    """T_world_tcp (4, 4) of a ``KinematicsState``."""
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = state.R_tcp, state.p_tcp
    return T


def wrist_pose(name: str, q: np.ndarray | None, robot_info: dict | None, options) -> np.ndarray:
    """T_world_camera (4, 4) of frame ``name`` at joints ``q``: T_world_tcp(q) @ ``options.hand_eye``,
    the robot being ``options.robot``, else the one the recording names, else the FR3."""
    if q is None:
        raise FrameError(name, "--hand-eye needs the frame's joint positions (joints/ or /joint_states)")
    robot = options.robot or (robot_info or {}).get("robot", "fr3")
    return tcp_pose(robot, q) @ options.hand_eye


def on_wrist(frames, robot_info: dict | None, options) -> Iterator:
    """``frames`` as they are, or, given ``options.hand_eye``, each posed by ``wrist_pose``."""
    if options.hand_eye is None:
        yield from frames
        return
    for f in frames:
        yield replace(f, T_world_camera=wrist_pose(f.name, f.q_robot, robot_info, options))
