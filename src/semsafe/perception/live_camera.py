"""A live RGB-D camera as a ``FrameSource``: what RealSense and Orbbec cameras share.

A subclass opens its SDK's pipeline (depth aligned to colour) in ``_start``, returns one
frame's colour (H, W, 3) uint8 RGB, depth (H, W) float32 [m], K (3, 3) and time stamp [s] in
``_next``, and closes the pipeline in ``_stop``, which runs however the stream ends (the last
frame asked for, Ctrl+C, an error). The camera's pose is the fixed T_world_camera of
``--camera-pose`` (a camera on the table, calibrated once); a camera without one is an error,
since a map in the camera's own frame would put every object in the wrong place for the robot.
The stream ends after ``max_frames`` (kept frames), otherwise it runs until interrupted.
"""

from __future__ import annotations

from collections.abc import Iterator
from itertools import count

import numpy as np

from semsafe.exceptions import FrameError
from semsafe.perception.rgbd_frame import RGBDFrame
from semsafe.perception.source_options import SourceOptions


class LiveCamera:
    """A live camera's frames (module doc); subclasses name ``kind`` and talk to the SDK."""

    kind = "camera"

    def __init__(self, serial: str | None, options: SourceOptions) -> None:
        if options.camera_pose is None:
            raise FrameError(
                f"{self.kind}:{serial or ''}",
                "a live camera needs --camera-pose FILE (its T_world_camera, 4x4) to place what it sees",
            )
        if options.hand_eye is not None:
            raise FrameError(
                f"{self.kind}:", "--hand-eye reads joint states from a bag; a live camera is fixed"
            )
        self.serial, self.options = serial, options
        self.description = f"live {self.kind} camera {serial or '(first found)'}"
        self.robot_info = None
        self.expected_frames = options.max_frames

    def _start(self) -> None:
        raise NotImplementedError

    def _next(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        raise NotImplementedError

    def _stop(self) -> None:
        raise NotImplementedError

    def __iter__(self) -> Iterator[RGBDFrame]:
        self._start()
        try:
            kept = 0
            for index in count():
                color, depth, K, t = self._next()
                if index % self.options.stride:
                    continue
                yield RGBDFrame(f"{index:06d}", color, depth, K, self.options.camera_pose, time=t)
                kept += 1
                if kept == self.options.max_frames:
                    return
        finally:
            self._stop()
