"""Orbbec cameras (Femto Bolt, Femto Mega, Astra 2, Gemini 2) through ``pyorbbecsdk`` (the
``orbbec`` extra, PyPI's ``pyorbbecsdk2``): the default colour and depth profiles, depth
aligned to colour by ``AlignFilter``, K from the pipeline's colour intrinsics, depth in the
frame's units times its depth scale [mm/unit]; colour in RGB, BGR or MJPG."""

from __future__ import annotations

import io

import numpy as np
from PIL import Image

from semsafe.exceptions import FrameError
from semsafe.extras import require
from semsafe.perception.live_camera import LiveCamera

TIMEOUT_MS = 5000


def _sdk():
    return require("pyorbbecsdk", "orbbec", "orbbec:")


class OrbbecSource(LiveCamera):
    """A live Orbbec camera (``live_camera`` doc)."""

    kind = "orbbec"

    def _start(self) -> None:
        ob = self.ob = _sdk()
        if self.serial:
            devices = ob.Context().query_devices()
            self.pipeline = ob.Pipeline(devices.get_device_by_serial_number(self.serial))
        else:
            self.pipeline = ob.Pipeline()
        config = ob.Config()
        for sensor in (ob.OBSensorType.COLOR_SENSOR, ob.OBSensorType.DEPTH_SENSOR):
            config.enable_stream(
                self.pipeline.get_stream_profile_list(sensor).get_default_video_stream_profile()
            )
        try:
            self.pipeline.start(config)
        except Exception as exc:  # the SDK raises its own OBError
            raise FrameError(f"orbbec:{self.serial or ''}", f"no Orbbec camera answers: {exc}") from exc
        self.started = True
        self.align = ob.AlignFilter(align_to_stream=ob.OBStreamType.COLOR_STREAM)
        rgb = self.pipeline.get_camera_param().rgb_intrinsic
        self.K = np.array([[rgb.fx, 0.0, rgb.cx], [0.0, rgb.fy, rgb.cy], [0.0, 0.0, 1.0]])

    def _next(self):
        frames = None
        for _ in range(TIMEOUT_MS // 100):
            frames = self.pipeline.wait_for_frames(100)
            if (
                frames is not None
                and frames.get_color_frame() is not None
                and frames.get_depth_frame() is not None
            ):
                break
        else:
            raise FrameError("orbbec:", f"no colour and depth frame within {TIMEOUT_MS} ms")
        frames = self.align.process(frames).as_frame_set()
        color, depth = frames.get_color_frame(), frames.get_depth_frame()
        h, w = depth.get_height(), depth.get_width()
        units = np.frombuffer(depth.get_data(), dtype=np.uint16).reshape(h, w)
        metres = units.astype(np.float32) * np.float32(depth.get_depth_scale() / 1000.0)
        return self._rgb(color), metres, self.K, color.get_timestamp() / 1000.0

    def _rgb(self, color) -> np.ndarray:
        fmt, data = color.get_format(), np.asarray(color.get_data(), dtype=np.uint8)
        h, w = color.get_height(), color.get_width()
        if fmt == self.ob.OBFormat.MJPG:
            with Image.open(io.BytesIO(data.tobytes())) as img:
                return np.asarray(img.convert("RGB"))
        if fmt in (self.ob.OBFormat.RGB, self.ob.OBFormat.BGR):
            px = data.reshape(h, w, 3)
            return np.ascontiguousarray(px[:, :, ::-1] if fmt == self.ob.OBFormat.BGR else px)
        raise FrameError("orbbec:", f"colour format {fmt} is not read; set the camera to RGB, BGR or MJPG")

    def _stop(self) -> None:
        if getattr(self, "started", False):
            self.pipeline.stop()
