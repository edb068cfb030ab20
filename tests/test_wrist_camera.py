"""A camera on the wrist: hand-eye calibration from a rendered ChArUco board, and a desk
perceived from a wrist sweep posed by the joint states and the calibrated transform."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from semsafe.cli.main import main
from semsafe.perception.frame_folder import load_frames, save_frames
from semsafe.perception.frame_source import SourceOptions, open_source
from semsafe.sim.wrist_sweep import WRIST_MOUNT
from semsafe.world.safety_map import load_safety_map
from semsafe.world.scene import load_scene

SCENES = Path(__file__).resolve().parents[1] / "src/semsafe/sim/scenes"


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    """Ten wrist views of a board on the table, and semsafe calibrate's result from them."""
    root = tmp_path_factory.mktemp("wrist")
    argv = ["render", str(SCENES / "laptop_books_none.yaml"), "--wrist", "board", "--views", "10"]
    assert main([*argv, "-o", str(root / "board")]) == 0
    assert main(["calibrate", str(root / "board"), "-o", str(root / "hand_eye.json")]) == 0
    return root, json.loads((root / "hand_eye.json").read_text())


def test_calibrate_recovers_the_wrist_mount_from_ten_board_views(calibrated):
    _, doc = calibrated
    X = np.array(doc["T_tcp_camera"])
    error_mm = 1000 * np.linalg.norm(X[:3, 3] - WRIST_MOUNT[:3, 3])
    error_deg = np.degrees(Rotation.from_matrix(X[:3, :3].T @ WRIST_MOUNT[:3, :3]).magnitude())
    assert doc["views"] == 10 and doc["skipped_views"] == 0
    assert error_mm <= 2.0 and error_deg <= 0.2, (error_mm, error_deg)
    assert doc["board_spread_m"] < 0.002 and doc["board_spread_deg"] < 0.2


def test_frames_posed_by_joints_and_hand_eye_match_the_rendered_poses(calibrated):
    root, _ = calibrated
    rendered = load_frames(root / "board")
    posed = list(open_source(str(root / "board"), SourceOptions(hand_eye=WRIST_MOUNT)))
    for a, b in zip(rendered, posed, strict=True):  # the true mount gives the renderer's pose
        np.testing.assert_allclose(b.T_world_camera, a.T_world_camera, atol=1e-6)


def test_a_wrist_sweep_perceives_every_object_of_the_cluttered_desk(calibrated):
    root, _ = calibrated
    bag = root / "desk_bag"
    argv = ["render", str(SCENES / "cluttered_desk.yaml"), "--wrist", "desk", "--views", "20"]
    assert main([*argv, "--format", "mcap", "-o", str(bag)]) == 0
    out = root / "desk_map"
    argv = ["perceive", str(bag), "--hand-eye", str(root / "hand_eye.json"), "--held", "cup of water"]
    assert main([*argv, "-o", str(out)]) == 0
    labels = {o.label for o in load_safety_map(out).objects}
    assert labels == {o.name for o in load_scene(SCENES / "cluttered_desk.yaml").objects}


def test_calibration_inputs_without_joints_or_board_are_clear_errors(calibrated, tmp_path, capsys):
    root, _ = calibrated
    frames = [replace(f, q_robot=None) for f in load_frames(root / "board")[:3]]
    save_frames(tmp_path / "no_joints", frames)
    assert main(["calibrate", str(tmp_path / "no_joints"), "-o", str(tmp_path / "a.json")]) == 2
    assert "has no joint positions" in capsys.readouterr().err
    argv = ["calibrate", str(root / "board"), "--board-squares", "9x6", "-o", str(tmp_path / "b.json")]
    assert main(argv) == 2  # another board: no view shows it
    assert "the board was found in 0 views; at least 3 are needed" in capsys.readouterr().err
    assert (
        main(["calibrate", str(root / "board"), "--board-squares", "7by5", "-o", str(tmp_path / "c.json")])
        == 2
    )
    assert "COLUMNSxROWS" in capsys.readouterr().err
