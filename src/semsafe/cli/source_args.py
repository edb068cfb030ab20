"""The command-line options of a frame source (``perceive``, ``map``): what to read and how."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from semsafe.exceptions import FrameError

SOURCE_HELP = (
    "frames: a folder (semsafe, Replica, ScanNet or TUM RGB-D layout), a ROS bag (.bag, .mcap, .db3 "
    "or a rosbag2 folder) or a live camera (realsense:[SERIAL], orbbec:[SERIAL])"
)


def add_source_args(p: argparse.ArgumentParser) -> None:
    """The positional ``frames`` and the options of ``SourceOptions``."""
    p.add_argument("frames", help=SOURCE_HELP)
    g = p.add_argument_group("frame source")
    g.add_argument("--stride", type=int, default=1, help="use every N-th frame")
    g.add_argument("--max-frames", type=int, default=None, help="stop after this many frames (default: all)")
    g.add_argument(
        "--color-topic", default=None, help="bag: the colour image topic (found if the bag has one)"
    )
    g.add_argument(
        "--depth-topic", default=None, help="bag: the depth image topic (found if the bag has one)"
    )
    g.add_argument("--base-frame", default=None, help="bag: /tf frame of the map (default: the tree's root)")
    g.add_argument(
        "--camera-frame", default=None, help="bag: /tf frame of the camera (default: depth's frame_id)"
    )
    g.add_argument(
        "--hand-eye",
        default=None,
        metavar="FILE",
        help="wrist camera: T_tcp_camera (semsafe calibrate's JSON, or a 4x4 text matrix [m]); "
        "poses then come from the joint states",
    )
    g.add_argument(
        "--camera-pose",
        default=None,
        metavar="FILE",
        help='live camera: its fixed T_world_camera (a 4x4 text matrix [m], or JSON {"T_world_camera"})',
    )


def read_transform(path: str, key: str, flag: str) -> np.ndarray:
    """A rigid transform (4, 4) [m] from a JSON file ({key: 4x4}, as ``semsafe calibrate``
    writes) or a 4x4 text matrix."""
    try:
        text = Path(path).read_text()
        T = np.array(json.loads(text)[key] if text.lstrip().startswith("{") else np.loadtxt(path), float)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise FrameError(path, f"{flag} must hold a 4x4 {key}: {exc}") from exc
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise FrameError(path, f"{flag} must hold a finite 4x4 {key}")
    R = T[:3, :3]
    rigid = (
        np.allclose(R @ R.T, np.eye(3), atol=1e-6)
        and np.allclose(T[3], [0, 0, 0, 1])
        and np.linalg.det(R) > 0
    )
    if not rigid:
        raise FrameError(path, f"{flag} must hold a rigid transform {key} (a rotation and a translation)")
    return T


def open_frames(args: argparse.Namespace):
    """(source, robot spec, held object in the frames or None): the ``frames`` argument opened
    with the options (the robot and held object are those the recording names, else the FR3
    holding nothing)."""
    from semsafe.perception.frame_source import SourceOptions, open_source
    from semsafe.robots.loader import resolve_robot
    from semsafe.world.scene import parse_held

    options = SourceOptions(
        color_topic=args.color_topic,
        depth_topic=args.depth_topic,
        base_frame=args.base_frame,
        camera_frame=args.camera_frame,
        hand_eye=read_transform(args.hand_eye, "T_tcp_camera", "--hand-eye") if args.hand_eye else None,
        camera_pose=read_transform(args.camera_pose, "T_world_camera", "--camera-pose")
        if args.camera_pose
        else None,
        stride=args.stride,
        max_frames=args.max_frames,
    )
    source = open_source(args.frames, options)
    info = source.robot_info or {}
    return (
        source,
        resolve_robot(info.get("robot", "fr3")),
        parse_held(info.get("held"), "the recording's robot info"),
    )


def source_warnings(source) -> list[str]:
    """What a source dropped while it was read: colour images with no depth within the pairing
    tolerance, or (TUM) outside the ground truth."""
    dropped = getattr(source, "unpaired", 0) + getattr(source, "skipped", 0)
    return [f"{dropped} colour images had no depth image or pose and were skipped"] if dropped else []
