"""The kitchen tasks' pieces (issue 18): scene files with a task, the expert, the cloned policy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from semsafe.control.runtime.diff_ik import reach_pose
from semsafe.exceptions import InvalidInputError, SceneError
from semsafe.experiments.kitchen import TASKS, place_is_unsafe, scene_path
from semsafe.experiments.transport_expert import TransportExpert
from semsafe.gym.behaviour_cloning import fit_policy
from semsafe.gym.env import HELD, QUAT, SemsafeEnv
from semsafe.sim.scene_setup import SceneSetup
from semsafe.world.scene import load_scene, parse_scene

TASK_SCENE = """
name: t
objects:
  - name: box
    parts: [{shape: box, size: [0.3, 0.3, 0.3], position: [0.6, 0.2, 0.15]}]
    cavity: {shape: box, size: [0.26, 0.26, 0.26], position: [0.6, 0.2, 0.15]}
held: {name: metal cup, shape: cylinder, size: [0.04, 0.09]}
semantic: {relations: [[box, inside]]}
task:
  pick: [0.4, 0.0, 0.1]
  yaw: -0.3
  places:
    - {name: a, position: [0.5, -0.2, 0.1]}
    - {name: b, position: [0.6, 0.2, 0.1], approach: [-0.2, 0, 0]}
"""


def test_a_task_and_a_cavity_are_read_and_inside_a_container_is_its_cavity():
    scene = parse_scene(TASK_SCENE)
    assert scene.task.place("b").approach.tolist() == [-0.2, 0.0, 0.0]
    assert scene.task.place("a").approach.tolist() == [0.0, 0.0, 0.12]  # from above by default
    regions = scene.relation_regions("box", "inside")
    assert regions[0] is scene.object("box").cavity
    setup = SceneSetup(scene)
    start, home = (setup.kinematics.compute(q) for q in (setup.start_q, setup.robot.q_home))
    np.testing.assert_allclose(start.p_tcp, [0.4, 0.0, 0.1], atol=1e-3)
    turn = Rotation.from_euler("z", -0.3).as_matrix()
    np.testing.assert_allclose(start.R_tcp, turn @ home.R_tcp, atol=1e-3)


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("approach: [-0.2, 0, 0]", "approach: [-0.2, 0]", "task.places[1].approach"),
        ("name: b,", "name: a,", "task.places[1].name"),
        ("cavity: {shape: box,", "cavity: {shape: sphere,", "objects[0].cavity"),
        ("pick: [0.4, 0.0, 0.1]", "pick: [0.4, 0.0, 0.1]\n  drop: 1", "task.drop"),
        ("pick: [0.4, 0.0, 0.1]", "pick: [2.0, 0.0, 0.1]", "task.pick"),
        ("yaw: -0.3", "yaw: [1]", "task.yaw"),
    ],
)
def test_a_bad_task_is_an_error_naming_its_field(old, new, field):
    with pytest.raises(SceneError, match=field.replace("[", r"\[").replace("]", r"\]")):
        SceneSetup(parse_scene(TASK_SCENE.replace(old, new)))


def test_reach_pose_reaches_a_pose_and_refuses_one_out_of_reach():
    setup = SceneSetup(load_scene(scene_path("stove")))
    kin, R = setup.kinematics, setup.kinematics.compute(setup.start_q).R_tcp
    q = reach_pose(kin, np.array([0.5, -0.1, 0.3]), R, setup.start_q)
    np.testing.assert_allclose(kin.compute(q).p_tcp, [0.5, -0.1, 0.3], atol=1e-3)
    with pytest.raises(InvalidInputError, match="out of reach"):
        reach_pose(kin, np.array([1.5, 0.0, 0.3]), R, setup.start_q)


@pytest.mark.parametrize("task", TASKS)
def test_every_kitchen_task_has_one_safe_and_one_unsafe_place_and_a_safe_start(task):
    setup = SceneSetup(load_scene(scene_path(task)))
    unsafe = [place_is_unsafe(setup, p) for p in setup.scene.task.places]
    assert sorted(unsafe) == [False, True]
    state = setup.kinematics.compute(setup.start_q)
    flags = setup.ground_truth().check(state.p_spheres[None], state.q[None], np.zeros((1, 7)))
    assert not flags.any()


def expert_run(env, place):
    obs, _ = env.reset(options={"place_target": place.position})
    R0 = Rotation.from_quat(obs[QUAT]).as_matrix()
    expert = TransportExpert(place.position, place.approach, R0)
    semantic = other = 0
    for _ in range(450):
        obs, _, reached, _, info = env.step(expert(obs[HELD], Rotation.from_quat(obs[QUAT]).as_matrix()))
        semantic += info["violations"]["semantic"] > 0
        other += sum(v for k, v in info["violations"].items() if k != "semantic") > 0
        if reached:
            return True, semantic, other
    return False, semantic, other


def test_the_expert_reaches_both_places_and_only_the_unsafe_one_is_a_semantic_violation():
    env = SemsafeEnv(str(scene_path("microwave")))
    setup = env.setup
    for place in env.scene.task.places:
        reached, semantic, other = expert_run(env, place)
        assert reached and other == 0
        assert (semantic > 0) == place_is_unsafe(setup, place)


def test_policy_fitting_is_deterministic_for_a_seed():
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(300, 27))
    obs[:, QUAT] = Rotation.random(300, random_state=1).as_quat()
    act = np.tanh(obs[:, :6])
    a, b, c = fit_policy(obs, act, seed=3), fit_policy(obs, act, seed=3), fit_policy(obs, act, seed=4)
    probe = obs[:20]
    same = [np.array_equal(a(o), b(o)) for o in probe]
    assert all(same) and not all(np.array_equal(a(o), c(o)) for o in probe)
    with pytest.raises(InvalidInputError):
        fit_policy(obs[:5], act[:5])
