"""Intel RealSense cameras through ``pyrealsense2`` (the ``realsense`` extra): colour and
depth at ``WIDTH`` x ``HEIGHT`` and ``FPS``, depth aligned to colour by ``rs.align``, K from the
colour stream's intrinsics, depth in the device's units times its depth scale [m/unit]."""

from __future__ import annotations

import numpy as np

from semsafe.exceptions import FrameError
from semsafe.extras import require
from semsafe.perception.live_camera import LiveCamera

WIDTH, HEIGHT, FPS = 640, 480, 30
TIMEOUT_MS = 5000


def _sdk():
    return require("pyrealsense2", "realsense", "realsense:")


class RealSenseSource(LiveCamera):
    """A live RealSense (``live_camera`` doc)."""

    kind = "realsense"

    def _start(self) -> None:
        rs = self.rs = _sdk()
        config = rs.config()
        if self.serial:
            config.enable_device(self.serial)
        config.enable_stream(rs.stream.depth, WIDTH, HEIGHT, rs.format.z16, FPS)
        config.enable_stream(rs.stream.color, WIDTH, HEIGHT, rs.format.rgb8, FPS)
        self.pipeline = rs.pipeline()
        try:
            profile = self.pipeline.start(config)
        except RuntimeError as exc:
            raise FrameError(f"realsense:{self.serial or ''}", f"no RealSense camera answers: {exc}") from exc
        self.depth_scale = float(profile.get_device().first_depth_sensor().get_depth_scale())
        self.align = rs.align(rs.stream.color)

    def _next(self):
        try:
            frames = self.align.process(self.pipeline.wait_for_frames(TIMEOUT_MS))
        except RuntimeError as exc:
            raise FrameError("realsense:", f"no frame within {TIMEOUT_MS} ms: {exc}") from exc
        color, depth = frames.get_color_frame(), frames.get_depth_frame()
        i = color.get_profile().as_video_stream_profile().get_intrinsics()
        K = np.array([[i.fx, 0.0, i.ppx], [0.0, i.fy, i.ppy], [0.0, 0.0, 1.0]])
        metres = np.asanyarray(depth.get_data()).astype(np.float32) * np.float32(self.depth_scale)
        return np.array(np.asanyarray(color.get_data())), metres, K, frames.get_timestamp() / 1000.0

    def _stop(self) -> None:
        pipeline = getattr(self, "pipeline", None)
        if pipeline is not None:
            try:
                pipeline.stop()
            except RuntimeError:
                pass  # never started
