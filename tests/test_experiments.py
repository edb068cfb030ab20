"""The paper's other experiments (issue 18), each in its smallest configuration through main()."""

from __future__ import annotations

import json

import pytest

from semsafe.cli.main import main


def run(capsys, name, tmp_path, *extra):
    assert main(["experiments", name, "-o", str(tmp_path), "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


def test_caution_slows_the_approach_and_nothing_is_violated(capsys, tmp_path):
    doc = run(capsys, "caution", tmp_path)
    assert doc["violating_steps"] == {"normal": 0, "cautious": 0}
    assert doc["speed_ratio"] < 0.9 and (tmp_path / "caution.png").stat().st_size > 0
    # The figure's points: each step's certified rate, and the rate measured over the step
    # against the h it started from, lie on or below alpha(h).
    for run_ in ("normal", "cautious"):
        assert doc["rate_over_alpha"][run_]["certified"] <= 1.0 + 1e-6, doc["rate_over_alpha"]
        assert doc["rate_over_alpha"][run_]["measured"] <= 1.0, doc["rate_over_alpha"]


def test_the_rotation_constraint_lowers_angular_speed_and_tilt(capsys, tmp_path):
    doc = run(capsys, "rotation", tmp_path, "--episodes", "1")
    c, f = doc["modes"]["constrained"], doc["modes"]["free"]
    assert c["violating_steps"] == 0 and f["violating_steps"] == 0
    assert c["angular_speed_median"] < f["angular_speed_median"] and c["tilt_median"] < f["tilt_median"]
    assert doc["reduction"] == pytest.approx(
        1 - c["angular_speed_median"] / f["angular_speed_median"], abs=1e-3
    )


def test_clutter_counts_the_constraints_and_only_the_semantic_filter_keeps_out(capsys, tmp_path):
    doc = run(capsys, "clutter", tmp_path, "--episodes", "1")
    assert (
        doc["objects"] == 17
        and doc["constraints"]["semantic"] > 0
        and doc["constraints"]["joint limits"] == 14
    )
    assert doc["modes"]["semantic"]["violating_steps"] == 0
    assert doc["modes"]["geometric"]["violating_steps"] > 0 and doc["modes"]["none"]["violating_steps"] > 0


def test_data_collection_with_a_simulated_operator(capsys, tmp_path):
    doc = run(capsys, "data-collection", tmp_path, "--episodes", "1")
    f, u = doc["modes"]["filtered"], doc["modes"]["unfiltered"]
    assert f["violation_fraction"] == 0.0 and u["violation_fraction"] > 0.0
    assert f["completions_per_hour"] > 0 and "simulated" in doc["operator"]


def test_kitchen_tasks_with_a_learned_policy(capsys, tmp_path):
    doc = run(capsys, "kitchen", tmp_path, "--episodes", "1")
    assert [t["task"] for t in doc["tasks"]] == ["microwave", "stove", "fragile", "fire", "electrical"]
    for t in doc["tasks"]:
        r = t["results"]
        assert sorted(t["places"].values()) == ["safe", "unsafe"]
        # h is the filter's barrier on envelopes grown by its margin: a dip of 1e-4 is in the margin
        assert r["semantic"]["violating_steps"] == 0 and r["semantic"]["min_normalized_h"] > -0.01
        assert r["semantic"]["unsafe_reached_rate"] == 0.0
        assert r["geometric"]["semantic_violating_steps"] > 0 and r["geometric"]["min_normalized_h"] < 0.0
        assert r["none"]["semantic_violating_steps"] > 0
    assert sum(t["results"]["semantic"]["success_rate"] for t in doc["tasks"]) >= 4
    assert (tmp_path / "kitchen.png").stat().st_size > 0


def test_dynamic_scenes_a_live_map_keeps_out_where_the_map_of_t0_does_not(capsys, tmp_path):
    doc = run(capsys, "dynamic", tmp_path, "--episodes", "1")
    rows = doc["scenes"]
    assert len(rows) == 6
    assert all(r["live"]["violating_steps"] <= r["once"]["violating_steps"] for r in rows)
    assert sum(r["live"]["violating_steps"] for r in rows) < sum(r["once"]["violating_steps"] for r in rows)
    assert all(r["live"]["stale_steps"] == 0 for r in rows)
    # the figure's episode: with the map of t = 0 the cup goes above the laptop where it now is
    assert doc["min_clearance_m"]["once"] < 0.0 <= doc["min_clearance_m"]["live"]
    assert (tmp_path / "dynamic.png").stat().st_size > 0
    assert "moving_laptop_cup_of_water" in (tmp_path / "report.md").read_text()
