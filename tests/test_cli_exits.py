"""How commands end (issue 32): Ctrl+C, bad output paths and counts, renamed flags.

Ctrl+C is sent as SIGINT to a ``python -m semsafe`` subprocess once it shows it is working; the
properties judged are the exit code, the one line and what was written, not how fast.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import threading

import numpy as np
import pytest

from semsafe.cli.main import main
from semsafe.control.runtime.certified_loop import WATCHDOG_PERIODS
from semsafe.control.runtime.session_log import load_session
from semsafe.exceptions import RobotConnectionError
from semsafe.robots import franky_robot
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.safety_map import safety_map_from_scene
from semsafe.world.scene import load_scene

SCENE = str(SCENE_DIR / "laptop_books_cup_of_water.yaml")
HANG_GUARD = 240.0
"""[s] Only so that a broken stop fails the test instead of hanging it."""


def interrupted(args: list[str], ready: str) -> tuple[int, str, str]:
    """(exit code, stdout, stderr after the SIGINT) of ``semsafe ARGS`` sent SIGINT once a
    line of its stderr contains ``ready``."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "semsafe", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    guard = threading.Timer(HANG_GUARD, proc.kill)
    guard.start()
    try:
        for line in proc.stderr:
            if ready in line:
                break
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate()
    finally:
        guard.cancel()
    return proc.returncode, out, err


def test_ctrl_c_stops_an_evaluation_with_one_line_and_exit_130():
    code, out, err = interrupted(
        ["eval", SCENE, "--episodes", "6", "--duration", "10", "--workers", "2"], "episodes: 1/"
    )
    assert code == 130, err
    assert err.strip().splitlines()[-1] == "semsafe: eval interrupted", err
    assert "Traceback" not in err and out == ""


def test_ctrl_c_ends_teleop_with_its_summary_and_its_record(tmp_path):
    record = tmp_path / "run.npz"
    code, out, err = interrupted(
        ["teleop", SCENE, "--input", "careless", "--record", str(record)], "Ctrl+C stops"
    )
    assert code == 0, err
    assert "Traceback" not in err
    assert out.startswith("stopped by Ctrl+C after ") and "violating steps 0" in out, out
    assert f"recorded to {record}" in out
    session = load_session(record)
    assert len(session["q"]) > 0 and np.isfinite(session["q"]).all()


@pytest.fixture
def a_file(tmp_path):
    path = tmp_path / "a_file"
    path.write_text("not a folder")
    return path


def no_work(monkeypatch, *targets):
    """Make each of ``targets`` (module.attribute) fail the test if the command reaches it."""
    for target in targets:
        module, name = target.rsplit(".", 1)

        def reached(*args, _target=target, **kwargs):
            raise AssertionError(f"{_target} ran before the output path was checked")

        monkeypatch.setattr(f"{module}.{name}", reached)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["demo", "-o", "{file}"], "is a file, not a folder"),
        (["render", SCENE, "-o", "{file}/frames"], "cannot be made: "),
        (["perceive", "frames", "--held", "cup", "-o", "{file}"], "is a file, not a folder"),
        (["map", "frames", "-o", "{file}/map.npz"], "cannot be made: "),
        (["experiments", "caution", "-o", "{file}"], "is a file, not a folder"),
        (["eval", SCENE, "--results", "{file}/runs.jsonl"], "cannot be made: "),
        (["teleop", SCENE, "--input", "careless", "--record", "{tmp}/missing/run.npz"], "does not exist"),
        (["teleop", SCENE, "--input", "careless", "--record", "{tmp}/run.txt"], "must end in .npz"),
        (["reason", "--held", "knife", "--objects", "cat", "-o", "{tmp}"], "is a folder, not a file"),
    ],
)
def test_a_bad_output_path_is_one_line_and_exit_2_before_any_work(
    argv, message, a_file, tmp_path, capsys, monkeypatch
):
    no_work(
        monkeypatch,
        "semsafe.cli.demo.run_scenes",
        "semsafe.cli.eval_command.evaluate",
        "semsafe.sim.camera.render_scene",
        "semsafe.perception.frame_folder.load_frames",
        "semsafe.experiments.report.run_all",
        "semsafe.sim.scene_setup.SceneSetup",
        "semsafe.cli.reason_command._reasoner",
    )
    argv = [a.format(file=a_file, tmp=tmp_path) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and message in err, err


@pytest.mark.parametrize("count", ["0", "-1"])
def test_a_count_below_one_is_one_line_and_exit_2(count, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["experiments", "clutter", "--episodes", count])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "must be a positive integer" in err, err


@pytest.mark.parametrize(
    "argv, hint",
    [
        (["eval", SCENE, "--backend", "ray"], "--backend is now --executor"),
        (["reason", "--held", "knife", "--objects", "cat", "--backend", "openai"], "is now --reasoner"),
        (["perceive", "frames", "--held", "cup", "-o", "m", "--backend", "rules"], "is now --reasoner"),
    ],
)
def test_the_old_backend_flag_is_rejected_with_its_new_name(argv, hint, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2 and hint in capsys.readouterr().err


def test_teleop_on_a_safety_map_folder_says_it_has_no_ground_truth(tmp_path, capsys):
    folder = tmp_path / "map"
    safety_map_from_scene(load_scene(SCENE)).save(folder)
    assert main(["teleop", str(folder), "--input", "careless", "--duration", "0.5"]) == 0
    out = capsys.readouterr().out
    assert "no ground truth to score against (a safety map folder)" in out and "None" not in out, out


def test_franky_with_no_server_says_what_to_start(capsys):
    argv = ["teleop", SCENE, "--robot", "franky", "--input", "careless", "--duration", "1"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "no robot answers at 127.0.0.1" in err and "is franky-sim running?" in err, err


def test_teleop_has_an_fr3_hold_each_command_only_as_long_as_the_certificate_covers(monkeypatch, capsys):
    """The arm's own hold is the backstop when the loop's process (and its watchdog) dies: it
    must end when the watchdog would have zeroed the command, not 0.1 s later."""
    holds = []

    def connect(host, hold):
        holds.append(hold)
        raise RobotConnectionError(f"no robot answers at {host} (a test)")

    monkeypatch.setattr(franky_robot, "FrankyRobot", connect)
    argv = ["teleop", SCENE, "--robot", "franky", "--input", "careless", "--rate", "45", "--duration", "1"]
    assert main(argv) == 2 and "(a test)" in capsys.readouterr().err
    assert holds == [pytest.approx(WATCHDOG_PERIODS / 45.0)]
