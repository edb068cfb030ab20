"""The command line through main(argv): eval, demo, bench, and user errors (exit code 2)."""

from __future__ import annotations

import json

import pytest

from semsafe.cli.main import main
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.safety_map import load_safety_map


def test_eval_json_document(capsys):
    scene = str(SCENE_DIR / "books_cup_of_water.yaml")
    code = main(
        [
            "eval",
            scene,
            "--episodes",
            "2",
            "--duration",
            "2",
            "--seed",
            "5",
            "--json",
            "--workers",
            "1",
        ]
    )
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    (entry,) = doc["scenes"]
    assert entry["scene"] == "books_cup_of_water" and entry["episodes"] == 2
    for mode in ("none", "geometric", "semantic"):
        r = entry["results"][mode]
        assert 0.0 <= r["violation_rate_mean"] <= 1.0 and r["violation_rate_std"] >= 0.0
        assert r["steps"] > 3000 and 0 <= r["violating_steps"] <= r["steps"]
    assert entry["results"]["semantic"]["violating_steps"] == 0


def test_eval_table_text(capsys):
    scene = str(SCENE_DIR / "laptop_books_none.yaml")
    assert main(["eval", scene, "--episodes", "1", "--duration", "1", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "laptop_books_none" in out and "Semantic filter" in out


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("name: x\nobjects: []\nfoo: 1\n", "foo: unknown field"),
        (
            "name: x\nobjects: [{name: a, parts: [{shape: box, size: [1, 1], position: [0, 0, 0]}]}]\n",
            "objects[0].parts[0].size",
        ),
        (
            "name: x\nobjects: []\nsemantic: {relations: [[ghost, above]]}\n",
            "unknown object 'ghost'",
        ),
    ],
)
def test_bad_scene_files_exit_2_naming_file_and_field(tmp_path, capsys, text, message):
    path = tmp_path / "broken.yaml"
    path.write_text(text)
    assert main(["eval", str(path), "--episodes", "1"]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and message in err


def test_bad_arguments_exit_2():
    with pytest.raises(SystemExit) as exc:
        main(["eval", "x.yaml", "--rate", "0"])
    assert exc.value.code == 2


def test_demo_runs_the_chain_from_pixels_and_writes_json_plot_and_maps(tmp_path, capsys):
    """The default demo renders, maps, reasons and fits every Table II scene, then filters from
    the perceived maps: every object found, every true constraint recalled, none violated."""
    out = tmp_path / "demo"
    assert main(["demo", "--episodes", "1", "--duration", "1", "--output", str(out)]) == 0
    text = capsys.readouterr().out
    assert "{books}" in text and "lit candle" in text and "knife" in text
    assert "match" in text and "recall" in text  # the per-stage summary before Table II
    doc = json.loads((out / "demo.json").read_text())
    assert doc["geometry"] == "perceived" and len(doc["scenes"]) == 8
    for scene in doc["scenes"]:
        assert scene["perception"]["missed"] == 0 and scene["perception"]["spurious"] == 0, scene["scene"]
        assert scene["reasoning"]["recall"] == 1.0, scene["scene"]
        assert scene["results"]["semantic"]["violating_steps"] == 0, scene["scene"]
    assert (out / "demo.png").stat().st_size > 10_000
    assert (out / "maps" / "laptop_books_cup_of_water" / "safety_map.yaml").is_file()
    knife = out / "maps" / "balloons_paper_towel_knife"
    # the map names its own scene file (its frames were rendered for the cup-of-water row), and
    # keeps its clouds, so that it can be refitted
    assert load_safety_map(knife).provenance["scene_file"].endswith("balloons_paper_towel_knife.yaml")
    capsys.readouterr()
    assert main(["fit", str(knife), "--json"]) == 0
    assert set(json.loads(capsys.readouterr().out)["objects"]) == {"paper towel", "balloons_1", "balloons_2"}


def test_bench_json(capsys):
    assert main(["bench", "--steps", "60", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["objects"] == 17 and doc["rows"] > 500
    assert doc["step_us"]["median"] > 0 and doc["step_us"]["p99"] >= doc["step_us"]["median"]
    assert set(doc["solvers"]) == {"active-set", "daqp", "quadprog", "proxsuite"}
    assert doc["solvers"]["quadprog"]["max_abs_diff_to_daqp"] < 1e-4


def test_eval_selected_modes(capsys):
    scene = str(SCENE_DIR / "books_dry_sponge.yaml")
    assert main(["eval", scene, "--modes", "semantic", "--episodes", "1", "--duration", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert list(doc["scenes"][0]["results"]) == ["semantic"]


def test_eval_on_fitted_geometry(capsys):
    scene = str(SCENE_DIR / "books_cup_of_water.yaml")
    args = [
        "eval",
        scene,
        "--geometry",
        "fitted",
        "--modes",
        "semantic",
        "--episodes",
        "1",
        "--duration",
        "3",
    ]
    assert main([*args, "--json", "--workers", "1"]) == 0
    result = json.loads(capsys.readouterr().out)["scenes"][0]["results"]["semantic"]
    assert result["violating_steps"] == 0 and result["tcp_speed_mean"] > 0.01


def test_bench_on_a_generated_tabletop_reports_max_and_daqps_own_solve(capsys):
    assert main(["bench", "--objects", "8", "--seed", "3", "--steps", "40", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["objects"] == 8 and doc["scene"] == "tabletop_8_3"
    assert doc["step_us"]["max"] >= doc["step_us"]["p99"] >= doc["step_us"]["median"] > 0
    assert doc["daqp_solve_us"] == doc["solvers"]["daqp"]["solve_us"]
    ratio = doc["step_us"]["median"] / doc["daqp_solve_us"]["median"]
    assert doc["step_over_daqp_solve"] == pytest.approx(ratio, rel=0.01)


def test_recoveries_are_one_line_per_mode_not_a_warning_each_and_the_same_every_run(capsys):
    """Issue 32: the demo printed 66-105 'unsafe state' warnings beside a 0.00 % table."""
    scene = str(SCENE_DIR / "balloons_paper_towel_knife.yaml")
    runs = []
    for _ in range(2):
        assert main(["eval", scene, "--modes", "semantic", "--episodes", "5", "--duration", "5"]) == 0
        runs.append(capsys.readouterr())
    out, err = runs[0]
    assert "unsafe state" not in err and "WARNING" not in err, err
    line = next(x for x in out.splitlines() if "recovering from its own margins" in x)
    assert "the true shapes and constraints were never violated" in line, line

    def figures(text):  # every line but the wall times
        return [x for x in text.splitlines() if "of wall time" not in x]

    assert figures(runs[1].out) == figures(out)  # same seed, same figures and lines


def test_a_session_on_a_moving_scene_is_scored_where_its_objects_were(tmp_path, capsys):
    import numpy as np

    from semsafe.sim.scene_setup import SceneSetup
    from semsafe.world.scene import load_scene

    scene = SCENE_DIR / "moving_laptop_cup_of_water.yaml"
    q = np.asarray(SceneSetup(load_scene(scene)).start_q, float)  # the cup where the laptop is slid to by 5 s
    arrays = {"t": np.array([0.0, 0.1]), "q": np.stack([q, q]), "dq": np.zeros((2, 7))}
    arrays["scene"] = np.asarray("moving_laptop_cup_of_water")
    np.savez(tmp_path / "timed.npz", scene_t=np.array([0.0, 5.0]), **arrays)
    assert main(["eval", str(scene), "--session", str(tmp_path / "timed.npz"), "--json"]) == 0
    scored = json.loads(capsys.readouterr().out)
    assert scored["samples"] == 2 and scored["violating_steps"] == 1 == scored["per_kind"]["semantic"]
    np.savez(tmp_path / "untimed.npz", **arrays)  # a real robot's session: no scene clock
    assert main(["eval", str(scene), "--session", str(tmp_path / "untimed.npz")]) == 2
    assert "has no scene times" in capsys.readouterr().err


def test_a_session_is_not_scored_against_another_scene(tmp_path, capsys):
    from semsafe.control.runtime.session_log import SessionLog

    session = SessionLog(("x",), 45.0, "semantic", "laptop_books_cup_of_water").save(tmp_path / "run.npz")
    assert main(["eval", str(SCENE_DIR / "books_cup_of_water.yaml"), "--session", str(session)]) == 2
    err = capsys.readouterr().err
    assert "was recorded on scene 'laptop_books_cup_of_water', not 'books_cup_of_water'" in err, err
