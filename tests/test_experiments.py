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
