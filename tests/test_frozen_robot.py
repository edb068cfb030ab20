"""No robot frozen for good (issue 34): rows no joint can change, frozen episodes, stops by
reason, scenes whose perception fails, and random scenes kept clear of the robot's base."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np

import semsafe.sim.evaluate as evaluate_module
from semsafe.cli.main import main
from semsafe.control.barriers import fixed_spheres
from semsafe.control.barriers.fixed_spheres import fixed_overlaps
from semsafe.control.certifier.filter_result import FilterResult, FilterStatus
from semsafe.geometry.shapes.surface_sampling import sample_surface
from semsafe.perception.segmentation import NoTablePlane
from semsafe.sim.random_scenes import BASE_CLEARANCE, random_scene
from semsafe.sim.rollout import FROZEN_AFTER, Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.safety_map import safety_map_from_scene

AGAINST_THE_BASE = """
name: box_at_the_base
description: a box put down against the robot's base
robot: fr3
objects:
  - name: box
    parts: [{shape: box, size: [0.1, 0.1, 0.1], position: [0.2, 0.0, 0.05]}]
  - name: laptop
    parts: [{shape: box, size: [0.32, 0.22, 0.02], position: [0.55, 0.25, 0.01]}]
held: {name: cup of water, shape: cylinder, size: [0.04, 0.10]}
semantic:
  relations: [[laptop, above]]
  caution: [laptop]
  rotation: constrained
"""
REPORT = "the box's envelope overlaps the robot's base (link0) by"


def test_an_object_against_the_base_is_reported_once_and_the_filter_still_moves(
    tmp_path, capsys, monkeypatch
):
    """The box's envelope (grown by the base sphere's radius and the margin) holds a base
    sphere's centre: that row has no gradient, and it used to stop every step of every episode.
    Now it is one line when the filter is built, and the arm moves, certified."""
    monkeypatch.setattr(fixed_spheres, "_reported", set())  # reported once per process: this test's
    scene = tmp_path / "box_at_the_base.yaml"
    scene.write_text(AGAINST_THE_BASE)
    args = [str(scene), "--episodes", "2", "--modes", "semantic", "--duration", "2", "--workers", "1"]
    assert main(["eval", *args]) == 0
    lines = [line for line in capsys.readouterr().err.splitlines() if REPORT in line]
    assert len(lines) == 1 and "cm: move the box or check its envelope" in lines[0]
    assert main(["eval", *args, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    entry = doc["scenes"][0]
    semantic = entry["results"]["semantic"]
    assert len(entry["scene_errors"]) == 1 and entry["scene_errors"][0].startswith(REPORT)
    assert semantic["stops"] == 0 and semantic["stops_by_reason"] == {} and semantic["frozen_episodes"] == 0
    assert semantic["violating_steps"] == 0 and semantic["tcp_speed_mean"] > 0.05
    assert doc["totals"] == {
        "episodes": 2,
        "frozen_episodes": 0,
        "stops_by_reason": {},
        "scene_errors": 1,
        "failed_scenes": [],
    }


class AlwaysStops:
    """A filter that answers every step with the infeasible stop (u = 0)."""

    def __init__(self, setup: SceneSetup) -> None:
        self.constraints = setup.make_filter("semantic", 45.0).constraints

    def latch_orientation(self, q) -> None:
        pass

    def step(self, q, u_cmd) -> FilterResult:
        zero = np.zeros_like(u_cmd)
        return FilterResult(zero, FilterStatus.STOP_INFEASIBLE, (), np.zeros(0), 0, False, 0.0, 0.0, "stop")


def test_an_episode_stopped_for_more_than_a_second_while_commanded_is_frozen(small_setup):
    sim = Simulation(small_setup)

    def moving(t, p, R):
        return np.array([0.05, 0.0, 0.0, 0.0, 0.0, 0.0])

    def still(t, p, R):
        return np.zeros(6)

    short = sim.run(moving, AlwaysStops(small_setup), 45.0, 0.9 * FROZEN_AFTER)
    frozen = sim.run(moving, AlwaysStops(small_setup), 45.0, 1.5 * FROZEN_AFTER)
    idle = sim.run(still, AlwaysStops(small_setup), 45.0, 1.5 * FROZEN_AFTER)
    assert not short.frozen and frozen.frozen and not idle.frozen
    assert frozen.stops == frozen.filter_steps
    assert frozen.stops_by_reason == {"stop: infeasible": frozen.stops}


def test_a_scene_whose_perception_fails_is_recorded_and_the_campaign_goes_on(monkeypatch, capsys):
    """Perception is replaced here by the scene's own map (its clouds sampled on the true
    surfaces), and fails (no table plane) for one
    scene: the campaign records it in ``failed_scenes`` with its reason and runs the other."""
    failing, fine = "balloons_paper_towel_lit_candle", "laptop_books_cup_of_water"

    def perceive(scene, settings, progress):
        if scene.name == failing:
            raise NoTablePlane("no table plane found: the tabletop segmenter needs a support surface")
        exact = safety_map_from_scene(scene)
        rng = np.random.default_rng(0)
        clouds = [np.vstack([sample_surface(p, 500, rng)[0] for p in o.parts]) for o in scene.objects]
        objects = tuple(replace(o, points=c) for o, c in zip(exact.objects, clouds, strict=True))
        return replace(exact, objects=objects)

    monkeypatch.setattr(evaluate_module, "perceived_safety_map", perceive)
    scenes = [str(SCENE_DIR / f"{failing}.yaml"), str(SCENE_DIR / f"{fine}.yaml")]
    argv = ["eval", *scenes, "--geometry", "perceived", "--episodes", "1", "--duration", "1"]
    argv += ["--workers", "1", "--modes", "semantic"]
    assert main([*argv, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [s["scene"] for s in doc["scenes"]] == [fine]
    failed = doc["totals"]["failed_scenes"]
    assert [(f["scene"], f["path"]) for f in failed] == [(failing, scenes[0])]
    assert failed[0]["reason"].startswith("no table plane found")
    assert main(argv) == 0
    assert f"{failing}: perception failed, left out: no table plane" in capsys.readouterr().err


def test_random_scenes_keep_clear_of_the_base():
    """Among them the three scenes that froze (``random_9590``, ``random_10642``,
    ``random_10858``: a laptop's envelope over the base sphere)."""
    for seed in [*range(30), 9590, 10642, 10858]:
        scene = random_scene(seed)
        setup = SceneSetup(scene)
        parts = [(o.name, p) for o in scene.objects for p in o.parts]
        margin = setup.settings.margin.cartesian
        assert fixed_overlaps(setup.kinematics, parts, margin + BASE_CLEARANCE) == (), scene.name


def test_random_55501_is_perceived(capsys):
    """A laptop, a phone, a tissue box, a paper towel, a candle and a balloon: the tabletop
    segmenter once found no table plane here and ended the campaign."""
    argv = ["eval", "random:55501", "--geometry", "perceived", "--episodes", "1", "--duration", "1"]
    assert main([*argv, "--modes", "semantic", "--workers", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["totals"]["failed_scenes"] == []
    perception = doc["scenes"][0]["perception"]
    assert perception["matched"] == 6 and perception["missed"] == perception["spurious"] == 0
