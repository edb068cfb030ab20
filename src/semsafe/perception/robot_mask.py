"""Remove the robot's own pixels from a frame, from its kinematics at that frame's joint positions.

Real frames show the arm and what it holds; neither is a scene object. Every collision sphere
of the arm and of the held object (``kinematics_holding``: the spheres the filter guards the
robot by, which cover its links' outer shells) is placed at the frame's ``q_robot``, and every
pixel whose back-projected point lies within a sphere grown by ``margin`` [m] (depth noise,
calibration) loses its depth reading, so no segmenter sees it. A frame without joint positions
is returned unchanged.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.spatial import cKDTree

from semsafe.exceptions import FrameError
from semsafe.perception.rgbd_frame import RGBDFrame
from semsafe.robots.kinematics import Kinematics

ROBOT_MARGIN = 0.03
"""[m] How far beyond its collision spheres a point still counts as the robot's."""


def robot_pixels(frame: RGBDFrame, kinematics: Kinematics, margin: float = ROBOT_MARGIN) -> np.ndarray:
    """Mask (H, W) of the pixels whose points lie on the robot (module doc)."""
    mask = np.zeros(frame.depth.shape, dtype=bool)
    if frame.q_robot is None:
        return mask
    if frame.q_robot.shape != (kinematics.dof,):
        raise FrameError(frame.name, f"q_robot has {frame.q_robot.size} joints, the robot {kinematics.dof}")
    centres = kinematics.compute(frame.q_robot).p_spheres
    reach = kinematics.radii + margin
    points, flat = frame.points()
    tree = cKDTree(points)
    hit = np.zeros(len(points), dtype=bool)
    for centre, r in zip(centres, reach, strict=True):
        hit[tree.query_ball_point(centre, r)] = True
    mask.reshape(-1)[flat[hit]] = True
    return mask


def without_robot(frame: RGBDFrame, kinematics: Kinematics, margin: float = ROBOT_MARGIN) -> RGBDFrame:
    """The frame with the robot's pixels' depth removed (0 = no reading)."""
    mask = robot_pixels(frame, kinematics, margin)
    if not mask.any():
        return frame
    depth = frame.depth.copy()
    depth[mask] = 0.0
    return replace(frame, depth=depth)
