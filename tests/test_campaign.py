"""Evaluation campaigns: random scenes from seeds, results streamed to a file and resumed, and
the same episodes on a local Ray cluster as in the process pool (issue 16)."""

from __future__ import annotations

import json

import numpy as np

from semsafe.cli.main import main
from semsafe.reasoning.hazard_rules import rules_context
from semsafe.sim.random_scenes import random_scene
from semsafe.sim.scene_setup import SceneSetup


def test_random_scenes_are_seeded_safe_at_the_start_and_reasoned():
    for seed in range(20):
        a, b = random_scene(seed), random_scene(seed)
        assert [(o.name, o.parts[0].position.tolist()) for o in a.objects] == [
            (o.name, o.parts[0].position.tolist()) for o in b.objects
        ]
        assert 2 <= len(a.objects) <= 6 and a.held is not None and a.name == f"random_{seed}"
        ctx = rules_context(a.held.name, [o.name for o in a.objects])
        assert a.semantic.relations == ctx.relations and a.semantic.caution == ctx.caution
        setup = SceneSetup(a)
        p = setup.kinematics.compute(setup.start_q).p_spheres[None]
        assert not setup.ground_truth().check(p, setup.start_q[None], np.zeros((1, 7))).any()
    assert len({tuple(o.name for o in random_scene(s).objects) for s in range(20)}) > 10


def _eval(capsys, *extra):
    argv = [
        "eval",
        "--random-scenes",
        "3",
        "--seed",
        "7",
        "--episodes",
        "2",
        "--duration",
        "1",
        "--json",
        *extra,
    ]
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


TIMINGS = ("episode_wall_s", "episode_filter_s")


def without_timings(doc):
    """The eval document less its wall times (they differ from run to run)."""
    if isinstance(doc, dict):
        return {k: without_timings(v) for k, v in doc.items() if k not in TIMINGS}
    if isinstance(doc, list):
        return [without_timings(v) for v in doc]
    return doc


def test_results_stream_to_a_file_and_a_campaign_resumes(tmp_path, capsys):
    results = tmp_path / "campaign.jsonl"
    full = _eval(capsys, "--results", str(results))
    lines = results.read_text().splitlines()
    assert len(lines) == 3 * 3 * 2  # scenes x modes x episodes, one line each
    assert {json.loads(line)["task"][0] for line in lines} == {"random:7", "random:8", "random:9"}
    results.write_text("\n".join(lines[:7]) + "\n" + lines[7][:40])  # stopped mid-write
    resumed = _eval(capsys, "--results", str(results), "--resume")
    assert without_timings(resumed) == without_timings(full)
    again = results.read_text().splitlines()  # the cut line dropped, its task run again
    assert len(again) == len(lines) and all(json.loads(line)["result"] for line in again)
    for scene in full["scenes"]:
        semantic = scene["results"]["semantic"]
        assert semantic["violating_steps"] == 0
        assert semantic["episode_wall_s"] > semantic["episode_filter_s"] > 0.0


def test_the_ray_backend_runs_the_same_episodes(capsys):
    local = _eval(capsys, "--workers", "1")
    on_ray = _eval(capsys, "--executor", "ray")
    assert without_timings(on_ray) == without_timings(local)


def test_tabletop_benchmark_scenes_are_seeded_and_start_safe():
    from semsafe.sim.random_scenes import _acceptable, tabletop_scene

    def centres(scene):
        return np.array([o.parts[0].position for o in scene.objects])

    a, b = tabletop_scene(50, 1), tabletop_scene(50, 1)
    assert len(a.objects) == 50 and np.array_equal(centres(a), centres(b))
    assert not np.array_equal(centres(a), centres(tabletop_scene(50, 2)))
    assert len(a.semantic.relations) == 50 and set(a.semantic.caution) == {o.name for o in a.objects}
    assert _acceptable(tabletop_scene(200, 0), safe_start=True)
