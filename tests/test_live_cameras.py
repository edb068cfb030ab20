"""Live cameras through fake SDK modules (no camera here): RealSense (pyrealsense2's API) and
Orbbec (pyorbbecsdk's), replaying a rendered frame as a fixed camera would see it."""

from __future__ import annotations

import io
import json
import sys
import types
from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

from semsafe.cli.main import main
from semsafe.exceptions import FrameError
from semsafe.perception.frame_folder import load_frames, save_frames
from semsafe.perception.frame_source import SourceOptions, open_source


@pytest.fixture(scope="module")
def still(tmp_path_factory):
    """One rendered view of the small scene, the arm hidden: (frame, folder of it 3 times)."""
    from conftest import SMALL_SCENE

    root = tmp_path_factory.mktemp("live")
    (root / "scene.yaml").write_text(SMALL_SCENE)
    argv = ["render", str(root / "scene.yaml"), "-o", str(root / "r"), "--views", "1", "--hide-robot"]
    assert main([*argv, "--width", "320", "--height", "240"]) == 0
    frame = replace(load_frames(root / "r")[0], masks=None, labels={})
    save_frames(root / "still", [replace(frame, name=f"{i:06d}") for i in range(3)])
    np.savetxt(root / "pose.txt", frame.T_world_camera)
    return frame, root


class _Log:
    def __init__(self):
        self.calls = []


def fake_realsense(frame, log, fail_after=None):
    """A module with the part of pyrealsense2's API the source uses, streaming ``frame``."""
    mm = np.round(frame.depth * 1000).astype(np.uint16)
    K = frame.intrinsics
    rs = types.SimpleNamespace(stream=types.SimpleNamespace(depth="depth", color="color"))
    rs.format = types.SimpleNamespace(z16="z16", rgb8="rgb8")
    intr = types.SimpleNamespace(fx=K[0, 0], fy=K[1, 1], ppx=K[0, 2], ppy=K[1, 2])
    profile = types.SimpleNamespace(
        as_video_stream_profile=lambda: types.SimpleNamespace(get_intrinsics=lambda: intr)
    )
    sensor = types.SimpleNamespace(get_depth_scale=lambda: 0.001)
    device = types.SimpleNamespace(first_depth_sensor=lambda: sensor)

    class Config:
        def enable_device(self, serial):
            log.calls.append(("device", serial))

        def enable_stream(self, *args):
            log.calls.append(("stream", *args))

    class Pipeline:
        n = 0

        def start(self, config):
            log.calls.append(("start",))
            return types.SimpleNamespace(get_device=lambda: device)

        def wait_for_frames(self, timeout_ms):
            Pipeline.n += 1
            if fail_after is not None and Pipeline.n > fail_after:
                raise KeyboardInterrupt  # the user's Ctrl+C while waiting
            color = types.SimpleNamespace(get_data=lambda: frame.color.copy(), get_profile=lambda: profile)
            depth = types.SimpleNamespace(get_data=lambda: mm)
            t = 1000.0 * Pipeline.n / 30
            return types.SimpleNamespace(
                get_color_frame=lambda: color, get_depth_frame=lambda: depth, get_timestamp=lambda: t
            )

        def stop(self):
            log.calls.append(("stop",))

    class Align:
        def __init__(self, to):
            log.calls.append(("align", to))

        def process(self, frames):
            return frames

    rs.config, rs.pipeline, rs.align = Config, Pipeline, Align
    return rs


def fake_orbbec(frame, log, color_format="RGB"):
    """A module with the part of pyorbbecsdk's API the source uses, streaming ``frame``."""
    mm = np.round(frame.depth * 1000).astype(np.uint16)
    h, w = mm.shape
    K = frame.intrinsics
    ob = types.SimpleNamespace()
    ob.OBSensorType = types.SimpleNamespace(COLOR_SENSOR="color", DEPTH_SENSOR="depth")
    ob.OBStreamType = types.SimpleNamespace(COLOR_STREAM="color")
    ob.OBFormat = types.SimpleNamespace(RGB="RGB", BGR="BGR", MJPG="MJPG", YUYV="YUYV")
    if color_format == "MJPG":
        buf = io.BytesIO()
        Image.fromarray(frame.color).save(buf, format="JPEG", quality=95)
        color_bytes = np.frombuffer(buf.getvalue(), np.uint8)
    else:
        color_bytes = (frame.color[:, :, ::-1] if color_format == "BGR" else frame.color).reshape(-1)
    rgb = types.SimpleNamespace(fx=K[0, 0], fy=K[1, 1], cx=K[0, 2], cy=K[1, 2])

    def video(data, fmt, t):
        return types.SimpleNamespace(
            get_data=lambda: data,
            get_format=lambda: fmt,
            get_height=lambda: h,
            get_width=lambda: w,
            get_timestamp=lambda: t,
            get_depth_scale=lambda: 1.0,
        )

    class FrameSet:
        def __init__(self, t):
            self.color, self.depth = video(color_bytes, color_format, t), video(mm.tobytes(), "Y16", t)

        def get_color_frame(self):
            return self.color

        def get_depth_frame(self):
            return self.depth

        def as_frame_set(self):
            return self

    class Pipeline:
        def __init__(self, device=None):
            self.n = 0
            log.calls.append(("pipeline", device))

        def get_stream_profile_list(self, sensor):
            return types.SimpleNamespace(get_default_video_stream_profile=lambda: sensor)

        def start(self, config):
            log.calls.append(("start", tuple(config.streams)))

        def get_camera_param(self):
            return types.SimpleNamespace(rgb_intrinsic=rgb)

        def wait_for_frames(self, timeout_ms):
            self.n += 1
            return None if self.n % 2 else FrameSet(100.0 * self.n)  # every other wait times out

        def stop(self):
            log.calls.append(("stop",))

    class Config:
        def __init__(self):
            self.streams = []

        def enable_stream(self, profile):
            self.streams.append(profile)

    class AlignFilter:
        def __init__(self, align_to_stream):
            log.calls.append(("align", align_to_stream))

        def process(self, frames):
            return frames

    devices = types.SimpleNamespace(get_device_by_serial_number=lambda s: f"device {s}")
    ob.Pipeline, ob.Config, ob.AlignFilter = Pipeline, Config, AlignFilter
    ob.Context = lambda: types.SimpleNamespace(query_devices=lambda: devices)
    return ob


def _map_json(argv, capsys):
    assert main([*argv, "--labels", "none", "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("camera", ["realsense", "orbbec"])
def test_a_live_camera_maps_as_the_folder_of_its_frames(camera, still, tmp_path, monkeypatch, capsys):
    frame, root = still
    log = _Log()
    module = fake_realsense(frame, log) if camera == "realsense" else fake_orbbec(frame, log)
    monkeypatch.setitem(sys.modules, "pyrealsense2" if camera == "realsense" else "pyorbbecsdk", module)
    pose = str(root / "pose.txt")
    live = _map_json(
        ["map", f"{camera}:1234", "--camera-pose", pose, "--max-frames", "3", "-o", str(tmp_path / "a")],
        capsys,
    )
    folder = _map_json(["map", str(root / "still"), "-o", str(tmp_path / "b")], capsys)
    assert live["frames"] == folder["frames"] == 3
    assert live["objects"] == folder["objects"] and len(live["objects"]) >= 2
    assert log.calls[-1] == ("stop",) and ("align", "color") in log.calls
    assert ("device", "1234") in log.calls or ("pipeline", "device 1234") in log.calls


def test_a_live_stream_stops_its_pipeline_on_ctrl_c_and_keeps_every_nth_frame(still, monkeypatch):
    frame, _ = still
    log = _Log()
    monkeypatch.setitem(sys.modules, "pyrealsense2", fake_realsense(frame, log, fail_after=7))
    source = open_source("realsense:", SourceOptions(stride=3, camera_pose=frame.T_world_camera))
    got = []
    with pytest.raises(KeyboardInterrupt):
        for f in source:
            got.append(f)
    assert [f.name for f in got] == ["000000", "000003", "000006"]
    assert got[1].time == pytest.approx(4 / 30) and np.array_equal(
        got[0].T_world_camera, frame.T_world_camera
    )
    np.testing.assert_allclose(got[0].depth, frame.depth, atol=5e-4)
    assert log.calls[-1] == ("stop",) and ("device", None) not in log.calls


@pytest.mark.parametrize("fmt", ["BGR", "MJPG"])
def test_orbbec_colour_in_bgr_or_mjpg_becomes_rgb(still, monkeypatch, fmt):
    frame, _ = still
    monkeypatch.setitem(sys.modules, "pyorbbecsdk", fake_orbbec(frame, _Log(), fmt))
    (got,) = list(open_source("orbbec:", SourceOptions(max_frames=1, camera_pose=frame.T_world_camera)))
    error = np.abs(got.color.astype(int) - frame.color).mean()
    assert error == 0 if fmt == "BGR" else error < 3


def test_a_live_camera_without_a_pose_or_sdk_is_a_clear_error(monkeypatch, tmp_path, capsys):
    with pytest.raises(FrameError, match="needs --camera-pose"):
        open_source("realsense:")
    monkeypatch.setitem(sys.modules, "pyorbbecsdk", None)  # not installed
    with pytest.raises(FrameError, match=r"pip install 'semsafe\[orbbec\]'"):
        list(open_source("orbbec:", SourceOptions(camera_pose=np.eye(4))))
    bad = tmp_path / "bad.txt"
    np.savetxt(bad, np.diag([2.0, 1, 1, 1]))
    argv = ["map", "realsense:", "--camera-pose", str(bad), "-o", str(tmp_path / "m")]
    assert main(argv) == 2
    assert "must hold a rigid transform T_world_camera" in capsys.readouterr().err


REALSENSE_API = {  # every name realsense_camera calls, class by class
    "pipeline": ["start", "wait_for_frames", "stop"],
    "config": ["enable_device", "enable_stream"],
    "align": ["process"],
    "composite_frame": ["get_color_frame", "get_depth_frame", "get_timestamp"],
    "frame": ["get_data", "get_profile"],
    "stream_profile": ["as_video_stream_profile"],
    "video_stream_profile": ["get_intrinsics"],
    "intrinsics": ["fx", "fy", "ppx", "ppy"],
    "pipeline_profile": ["get_device"],
    "device": ["first_depth_sensor"],
    "depth_sensor": ["get_depth_scale"],
}
ORBBEC_API = {  # every name orbbec_camera calls, class by class
    "Pipeline": ["get_stream_profile_list", "start", "stop", "wait_for_frames", "get_camera_param"],
    "Config": ["enable_stream"],
    "AlignFilter": ["process"],
    "StreamProfileList": ["get_default_video_stream_profile"],
    "FrameSet": ["get_color_frame", "get_depth_frame"],
    "Frame": ["as_frame_set"],
    "VideoFrame": ["get_data", "get_format", "get_height", "get_width", "get_timestamp"],
    "DepthFrame": ["get_depth_scale"],
    "OBCameraParam": ["rgb_intrinsic"],
    "OBCameraIntrinsic": ["fx", "fy", "cx", "cy"],
    "Context": ["query_devices"],
    "DeviceList": ["get_device_by_serial_number"],
}


@pytest.mark.parametrize(("module", "api"), [("pyrealsense2", REALSENSE_API), ("pyorbbecsdk", ORBBEC_API)])
def test_the_fakes_stand_for_names_the_real_sdks_have(module, api):
    """The fake devices above are only as good as their likeness: every class and member the
    camera sources use exists in the installed SDK (CI installs both)."""
    sdk = pytest.importorskip(module)
    missing = [
        f"{cls}.{name}"
        for cls, names in api.items()
        for name in names
        if not hasattr(getattr(sdk, cls), name)
    ]
    assert missing == []
    if module == "pyrealsense2":
        assert {sdk.stream.depth, sdk.stream.color, sdk.format.z16, sdk.format.rgb8}
    else:
        assert {sdk.OBFormat.RGB, sdk.OBFormat.BGR, sdk.OBFormat.MJPG, sdk.OBStreamType.COLOR_STREAM}
        assert {sdk.OBSensorType.COLOR_SENSOR, sdk.OBSensorType.DEPTH_SENSOR}
