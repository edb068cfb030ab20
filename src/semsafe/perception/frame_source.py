"""Where frames come from: one interface for folders, bags, TUM RGB-D and live cameras.

A ``FrameSource`` yields ``RGBDFrame``s in time order (colour (H, W, 3) uint8, depth (H, W)
[m], K (3, 3), T_world_camera (4, 4), ``time`` [s] where the source stamps frames), streaming:
a source holds a few frames at a time, never a whole recording. ``robot_info`` is what the
recording says of the robot in the frames and what it holds (``robot.json``'s
{"robot", "held"}), or None. ``open_source(spec, options)`` picks the source from ``spec``:

    a folder                semsafe, Replica or ScanNet layout (``frame_folder``), or TUM
                            RGB-D (``rgb.txt`` + ``depth.txt``, ``tum_rgbd``)
    a .bag file             ROS 1 bag (``ros_bag``)
    a folder with metadata.yaml, or a .mcap / .db3 file
                            ROS 2 bag, MCAP or SQLite (``ros_bag``)
    realsense:[SERIAL]      a live Intel RealSense (``realsense_camera``)
    orbbec:[SERIAL]         a live Orbbec camera (``orbbec_camera``)

The batch pipeline (``semsafe perceive``) and the live map read the same interface.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from itertools import islice
from pathlib import Path
from typing import Protocol

import numpy as np

from semsafe.exceptions import FrameError
from semsafe.perception.rgbd_frame import RGBDFrame

LIVE_PREFIXES = ("realsense:", "orbbec:")


class FrameSource(Protocol):
    """Frames in time order (module doc)."""

    description: str
    robot_info: dict | None
    expected_frames: int | None
    """How many frames the source will give, where it knows (progress bars), else None."""

    def __iter__(self) -> Iterator[RGBDFrame]: ...


@dataclass(frozen=True)
class SourceOptions:
    """How to read a source. Topics and frames are found automatically where a bag has one
    colour and one depth stream; ``hand_eye`` T_tcp_camera (4, 4) [m] (a wrist camera) makes
    every pose the TCP pose at the frame's joints times it, not the recorded pose or ``/tf``;
    ``camera_pose`` T_world_camera (4, 4) places a fixed live camera; ``stride`` keeps every N-th
    frame and ``max_frames`` ends the source after that many (None: all); colour and depth
    pair when their stamps differ by at most ``pair_tolerance`` [s]."""

    color_topic: str | None = None
    depth_topic: str | None = None
    base_frame: str | None = None
    camera_frame: str | None = None
    hand_eye: np.ndarray | None = None
    camera_pose: np.ndarray | None = None
    robot: str | None = None
    stride: int = 1
    max_frames: int | None = None
    pair_tolerance: float = 0.02

    def __post_init__(self) -> None:
        if self.stride < 1 or (self.max_frames is not None and self.max_frames < 1):
            raise FrameError("source", "--stride and --max-frames must be positive integers")
        if not (self.pair_tolerance >= 0):
            raise FrameError("source", "the pairing tolerance must be >= 0 s")

    def expected(self, available: int) -> int:
        """How many of ``available`` frames ``stride`` and ``max_frames`` keep."""
        kept = -(-available // self.stride)
        return kept if self.max_frames is None else min(kept, self.max_frames)

    def kept(self, items: Iterator) -> Iterator:
        """Every ``stride``-th of ``items``, at most ``max_frames`` of them."""
        stop = None if self.max_frames is None else self.max_frames * self.stride
        return islice(items, 0, stop, self.stride)


class FolderSource:
    """A frame folder (semsafe, Replica or ScanNet layout)."""

    def __init__(self, folder: str | Path, options: SourceOptions) -> None:
        from semsafe.perception.frame_folder import detect_layout, load_robot_info

        self.folder, self.options = Path(folder), options
        self.description = f"{detect_layout(folder)} frames {folder}"
        self.robot_info = load_robot_info(folder)
        images = self.folder / ("results" if (self.folder / "results").is_dir() else "color")
        count = sum(1 for p in images.iterdir() if not p.name.startswith("depth")) if images.is_dir() else 0
        self.expected_frames = options.expected(count)

    def __iter__(self) -> Iterator[RGBDFrame]:
        from semsafe.perception.frame_folder import iter_frames
        from semsafe.perception.wrist_camera import on_wrist

        frames = islice(iter_frames(self.folder, self.options.stride), self.options.max_frames)
        return on_wrist(frames, self.robot_info, self.options)


def open_source(spec: str, options: SourceOptions | None = None) -> FrameSource:
    """The source ``spec`` names (module doc)."""
    options = options or SourceOptions()
    if spec.startswith(LIVE_PREFIXES):
        kind, serial = spec.split(":", 1)
        if kind == "realsense":
            from semsafe.perception.realsense_camera import RealSenseSource

            return RealSenseSource(serial or None, options)
        from semsafe.perception.orbbec_camera import OrbbecSource

        return OrbbecSource(serial or None, options)
    path = Path(spec)
    if not path.exists():
        raise FrameError(spec, "no such folder, bag or camera (realsense:, orbbec:)")
    if path.suffix in (".bag", ".mcap", ".db3") or (path / "metadata.yaml").exists():
        from semsafe.perception.ros_bag import BagSource

        return BagSource(path, options)
    if (path / "rgb.txt").exists() and (path / "depth.txt").exists():
        from semsafe.perception.tum_rgbd import TumSource

        return TumSource(path, options)
    return FolderSource(path, options)
