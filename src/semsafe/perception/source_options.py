"""What every frame source is and how it is read: the ``FrameSource`` interface and its
``SourceOptions`` (``frame_source`` opens one by name)."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from itertools import islice
from typing import Protocol

import numpy as np

from semsafe.exceptions import FrameError
from semsafe.perception.rgbd_frame import RGBDFrame


class FrameSource(Protocol):
    """Frames in time order (``RGBDFrame``s with K, T_world_camera and, where stamped, ``time``
    [s]), streamed; ``robot_info`` what the recording says of the robot and what it holds
    ({"robot", "held"}, as ``robot.json``), or None."""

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
