"""Teleoperation inputs (issue 17): twist shaping and the device adapters, with fake devices."""

from __future__ import annotations

import json
import threading
import time
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from semsafe.cli.main import main
from semsafe.control.runtime.session_log import load_session
from semsafe.sim.scenes import SCENE_DIR
from semsafe.viz.input_devices import DEAD_ZONE, GamepadInput, SpaceMouseInput
from semsafe.viz.twist_shaping import TwistShaper


def test_the_shaper_is_proportional_clipped_rate_limited_and_smooth():
    shaper = TwistShaper(gain=2.0, v_max=0.25, a_max=1.5, tau=0.1)
    p, R = np.zeros(3), np.eye(3)
    first = shaper.follow(0.0, p, R, np.array([0.05, 0, 0]), R)
    assert np.allclose(first, 0.0)  # no time has passed: nothing changes at once
    v = [shaper.follow(0.01 * k, p, R, np.array([0.05, 0, 0]), R)[0] for k in range(1, 200)]
    assert np.all(np.diff(v) <= 1.5 * 0.01 + 1e-12)  # rate-limited
    assert v[-1] == pytest.approx(2.0 * 0.05, rel=1e-3)  # proportional, once settled
    far = TwistShaper()
    for k in range(400):
        twist = far.follow(
            0.01 * k, p, R, np.array([3.0, 0, 0]), Rotation.from_rotvec([0, 0, 2.0]).as_matrix()
        )
    assert np.linalg.norm(twist[:3]) == pytest.approx(far.v_max, rel=1e-3)  # clipped
    assert np.linalg.norm(twist[3:]) == pytest.approx(far.w_max, rel=1e-3)
    assert twist[5] > 0  # turns towards the target's yaw


class FakeSpaceMouse:
    def __init__(self, states):
        self.states = list(states)

    def read(self):
        time.sleep(0.002)
        return self.states.pop(0) if len(self.states) > 1 else self.states[0]


def wait_for(condition, timeout=30.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end and not condition():
        time.sleep(0.005)
    return condition()


def test_the_spacemouse_axes_become_the_twist_with_a_dead_zone():
    state = SimpleNamespace(x=1.0, y=-0.5, z=DEAD_ZONE / 2, roll=0.0, pitch=0.0, yaw=-1.0)
    device = SpaceMouseInput(FakeSpaceMouse([state]), v_max=0.2, w_max=0.5)
    try:
        assert wait_for(lambda: device.twist()[0] != 0)
        twist = device.twist()
    finally:
        device.close()
    half = (0.5 - DEAD_ZONE) / (1 - DEAD_ZONE)
    assert np.allclose(twist, [0.2, -0.2 * half, 0.0, 0.0, 0.0, -0.5])


def test_a_spacemouse_that_fails_mid_run_gives_zero():
    class Unplugged(FakeSpaceMouse):
        def read(self):
            if len(self.states) == 1:
                raise OSError("device unplugged")
            return super().read()

    moving = SimpleNamespace(x=1.0, y=0.0, z=0.0, roll=0.0, pitch=0.0, yaw=0.0)
    device = SpaceMouseInput(Unplugged([moving] * 20 + [moving]))
    assert wait_for(lambda: not device._thread.is_alive())
    assert np.all(device.twist() == 0.0)


def test_the_gamepad_sticks_become_the_twist():
    events = threading.Event()

    def read_events():
        if events.is_set():
            time.sleep(0.01)
            return []
        events.set()
        ev = SimpleNamespace
        return [ev(code="ABS_Y", state=-32768), ev(code="ABS_RX", state=16384), ev(code="BTN_SOUTH", state=1)]

    pad = GamepadInput(read_events, v_max=0.3, w_max=1.0)
    try:
        assert wait_for(lambda: pad.twist()[0] != 0)
        twist = pad.twist()
    finally:
        pad.close()
    assert twist[0] == pytest.approx(0.3)  # stick forward: +x at full speed
    assert twist[5] == pytest.approx(-(0.5 - DEAD_ZONE) / (1 - DEAD_ZONE))  # right stick right: yaw right
    assert np.all(twist[[1, 2, 3, 4]] == 0.0)


def test_teleop_runs_unattended_records_and_eval_scores_the_session(tmp_path, capsys):
    scene = str(SCENE_DIR / "laptop_books_cup_of_water.yaml")
    record = tmp_path / "session.npz"
    args = ["teleop", scene, "--input", "careless", "--duration", "2", "--json", "--record", str(record)]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["steps"] >= 10 and out["rate_hz"] > 0 and out["violating_steps"] == 0  # the rate is the load's
    assert set(out["latency_ms"]) == {"median", "p99"} and out["watchdog_stops"] >= 0
    assert load_session(record)["q"].shape == (out["steps"], 7)
    assert main(["eval", scene, "--session", str(record), "--json"]) == 0
    scored = json.loads(capsys.readouterr().out)
    assert scored["samples"] == out["steps"] and scored["violating_steps"] == 0


def test_eval_refuses_a_file_that_is_not_a_session(tmp_path, capsys):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    scene = str(SCENE_DIR / "laptop_books_cup_of_water.yaml")
    assert main(["eval", scene, "--session", str(bad)]) == 2
    assert "not a semsafe session file" in capsys.readouterr().err


def test_teleop_runs_from_a_safety_map_folder_with_no_ground_truth(tmp_path, capsys):
    from semsafe.world.safety_map import safety_map_from_scene
    from semsafe.world.scene import load_scene

    folder = tmp_path / "map"
    safety_map_from_scene(load_scene(SCENE_DIR / "laptop_books_cup_of_water.yaml")).save(folder)
    assert main(["teleop", str(folder), "--input", "careless", "--duration", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["steps"] > 30 and out["violating_steps"] is None  # a map has no ground truth
