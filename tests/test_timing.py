"""A loop that overruns its period (issue 16, defect 5): the filter built for the longest period
the loop may take keeps every ground-truth constraint, with periods jittering up to 2 dt."""

from __future__ import annotations

import pytest

from semsafe.control.certifier.map_filter import FilterSettings
from semsafe.exceptions import InvalidInputError
from semsafe.sim.operators import careless_operator
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.scene import load_scene

RATE = 45.0


@pytest.mark.parametrize("name", ["laptop_books_cup_of_water", "balloons_paper_towel_knife"])
def test_a_jittery_loop_up_to_twice_the_period_violates_nothing(name):
    scene = load_scene(SCENE_DIR / f"{name}.yaml")
    setup = SceneSetup(scene, FilterSettings(max_period=2.0 / RATE))
    sim = Simulation(setup)
    violating = filter_steps = steps = 0
    for episode in range(3):
        filt = setup.make_filter("semantic", RATE)
        result = sim.run(
            careless_operator(scene, episode), filt, RATE, 10.0, max_period=2.0 / RATE, seed=episode
        )
        violating += result.violating_steps
        filter_steps += result.filter_steps
        steps += result.steps
        assert result.tcp_speed_mean > 0.01  # the arm still moves
    assert violating == 0
    assert steps / filter_steps > 1.3 / RATE * 1000  # the holds really were longer than dt


def test_max_period_sets_the_discrete_time_conditions(small_setup):
    nominal = small_setup.make_filter("semantic", RATE)
    slow = SceneSetup(small_setup.scene, FilterSettings(max_period=2.0 / RATE)).make_filter("semantic", RATE)
    assert slow.dt == pytest.approx(2.0 / RATE) and nominal.dt == pytest.approx(1.0 / RATE)
    assert slow.speed_cap == pytest.approx(nominal.speed_cap / 2.0)
    with pytest.raises(InvalidInputError, match="max_period"):
        SceneSetup(small_setup.scene, FilterSettings(max_period=0.5 / RATE)).make_filter("semantic", RATE)
