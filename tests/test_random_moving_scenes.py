"""Random moving scenes (issue 34): seeded, below the speed bounds, clear of the robot's base
at every moment, and a campaign on them through ``main(argv)``."""

from __future__ import annotations

import json

import numpy as np

from semsafe.cli.main import main
from semsafe.control.barriers.fixed_spheres import fixed_overlaps
from semsafe.control.certifier.speed_bounds import SpeedBounds
from semsafe.reasoning.object_properties import is_alive
from semsafe.sim.random_moving_scenes import SAMPLES, random_moving_scene
from semsafe.sim.random_scenes import BASE_CLEARANCE, random_scene
from semsafe.sim.scene_setup import SceneSetup


def _reach(ob) -> float:
    """[m] The farthest point of an object's parts from its pivot."""
    return max(
        float(np.linalg.norm(p.position - ob.motion.pivot) + np.linalg.norm(p.half_extents)) for p in ob.parts
    )


def test_random_moving_scenes_are_seeded_below_their_bounds_and_clear_of_the_base():
    bounds = SpeedBounds()
    events = {"appear": 0, "hand": 0}
    for seed in range(12):
        scene, again = random_moving_scene(seed), random_moving_scene(seed)
        assert scene.name == f"random_moving_{seed}" and scene.dynamic
        assert [o.name for o in scene.objects] == [o.name for o in again.objects]
        assert all(
            np.array_equal(a.motion.offsets, b.motion.offsets)
            for a, b in zip(scene.objects, again.objects, strict=True)
        )
        static = random_scene(seed)
        assert scene.held == static.held and {o.name for o in static.objects} <= {
            o.name for o in scene.objects
        }
        assert sum(o.motion.moves and o.name in {s.name for s in static.objects} for o in scene.objects) == 1
        events["appear"] += any(o.motion.present[0] > 0.0 for o in scene.objects)
        events["hand"] += any(o.name == "hand" for o in scene.objects)
        for ob in scene.objects:
            bound = bounds.people if is_alive(ob.name) else bounds.objects
            assert ob.motion.top_speed(_reach(ob)) < bound, (scene.name, ob.name)
        setup = SceneSetup(scene)
        margin = setup.settings.margin.cartesian + BASE_CLEARANCE
        end = max(float(o.motion.times[-1]) for o in scene.objects if len(o.motion.times))
        for t in np.arange(0.0, end + SAMPLES, SAMPLES):
            parts = [
                (o.name, p) for o in scene.objects if o.motion.is_present(t) for p in o.parts_at(float(t))
            ]
            assert fixed_overlaps(setup.kinematics, parts, margin) == (), (scene.name, t)
        p = setup.kinematics.compute(setup.start_q).p_spheres[None]
        assert not setup.ground_truth().check(p, setup.start_q[None], np.zeros((1, 7)), np.zeros(1)).any()
    assert events["appear"] >= 2 and events["hand"] >= 2


def test_a_moving_campaign_through_main_is_certified_on_a_live_map(capsys):
    argv = ["eval", "--random-scenes", "1", "--moving", "--seed", "2", "--episodes", "1", "--duration", "6"]
    argv += ["--modes", "semantic", "--map-updates", "live", "--workers", "1", "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    scene = doc["scenes"][0]
    assert scene["scene"] == "random_moving_2" and scene["map_updates_source"] == "live"
    semantic = scene["results"]["semantic"]
    assert semantic["violating_steps"] == 0 and semantic["stops"] == 0 and semantic["frozen_episodes"] == 0
    assert scene["map_updates"]["count"] >= 55
    assert main(["eval", "--moving", "--episodes", "1"]) == 2
    assert "--moving" in capsys.readouterr().err
