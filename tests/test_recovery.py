"""Unsafe starts are recoveries, not stops (issue 16, defect 1)."""

from __future__ import annotations

import dataclasses
import json
import logging

import numpy as np
import pytest

from semsafe.cli.main import main
from semsafe.control.safety_filter import FilterStatus
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.scene import load_scene

ABOVE_THE_LAPTOP = [0.2605, 0.1082, 0.1921, -2.0065, -0.0238, 2.1127, 1.2489]
"""The held cup above the laptop, straight over its base: the region's gradient pointed down
through the laptop, against its collision rows, and the filter stopped for ever."""
IN_TWO_PARTS = [1.731, -0.353, -1.174, -2.219, -0.766, 2.829, 0.165]
"""The cup where the columns over the laptop's base and screen overlap: their sideways escape
directions cancelled and the robot stood still, recovering for ever."""


@pytest.mark.parametrize("start", [ABOVE_THE_LAPTOP, IN_TWO_PARTS], ids=["through-object", "two-parts"])
def test_an_unsafe_start_recovers_sideways_within_the_target(start, caplog):
    scene = load_scene(SCENE_DIR / "laptop_books_cup_of_water.yaml")
    setup = SceneSetup(dataclasses.replace(scene, start_q=np.array(start)))
    filt = setup.make_filter("semantic", 45.0)
    with caplog.at_level(logging.WARNING, logger="semsafe.control.safety_filter"):
        first = filt.step(setup.start_q, np.zeros(7))
    assert first.status is FilterStatus.RECOVERING and not first.status.stopped
    assert "semantic/laptop/above" in first.detail and np.abs(first.u_cert).max() > 0.05
    assert any("unsafe state" in r.message for r in caplog.records)
    result = Simulation(setup).run(
        lambda t, p, R: np.zeros(6), setup.make_filter("semantic", 45.0), 45.0, 3.0
    )
    assert result.start_unsafe and result.recovery_s is not None and result.recovery_s <= 1.5
    assert result.stops == 0
    assert {k: v for k, v in result.per_kind.items() if k != "semantic"} == {
        "environment": 0,
        "self": 0,
        "limits": 0,
    }


def test_a_safe_start_is_not_a_recovery(small_setup):
    result = small_setup.make_filter("semantic", 45.0).step(small_setup.start_q, np.zeros(7))
    assert result.status is FilterStatus.OK


def test_eval_reports_unsafe_starts_and_time_to_safe(tmp_path, capsys):
    text = (SCENE_DIR / "laptop_books_cup_of_water.yaml").read_text()
    text = "\n".join(line for line in text.splitlines() if not line.startswith("start_q"))
    path = tmp_path / "unsafe.yaml"
    path.write_text(text + f"\nstart_q: {ABOVE_THE_LAPTOP}\n")
    argv = ["eval", str(path), "--episodes", "2", "--duration", "2", "--workers", "1", "--json"]
    assert main(argv) == 0
    results = json.loads(capsys.readouterr().out)["scenes"][0]["results"]
    semantic = results["semantic"]
    assert semantic["start_unsafe"] == 2 and semantic["stops"] == 0
    assert semantic["recovery_s"]["unrecovered"] == 0 and semantic["recovery_s"]["max"] <= 1.5
    assert semantic["per_kind"]["environment"] == 0
    safe = tmp_path / "safe.yaml"
    safe.write_text(text)
    assert main(["eval", str(safe), "--episodes", "1", "--duration", "1", "--workers", "1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["scenes"][0]["results"]["semantic"]["recovery_s"] is None


def test_recoveries_are_logged_and_quiet_silences_them(tmp_path, capsys):
    text = (SCENE_DIR / "laptop_books_cup_of_water.yaml").read_text()
    path = tmp_path / "unsafe.yaml"
    path.write_text(text + f"\nstart_q: {ABOVE_THE_LAPTOP}\n")
    argv = ["eval", str(path), "--modes", "semantic", "--episodes", "1", "--duration", "1", "--workers", "1"]
    assert main(argv) == 0
    assert "semsafe: WARNING: unsafe state: recovering from semantic/laptop/above" in capsys.readouterr().err
    assert main(["--quiet", *argv]) == 0
    assert "unsafe state" not in capsys.readouterr().err
