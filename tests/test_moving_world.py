"""The world moves (issue 30): motion fields, mocap truth, the moving-envelope barrier's
guarantee, the live filter's swaps, stale maps and outpaced steps, the tracker, and an episode
through ``main(argv)``."""

from __future__ import annotations

import json
import logging
import time
from dataclasses import replace

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from semsafe.cli.main import main
from semsafe.control.certifier.filter_result import FilterStatus
from semsafe.control.certifier.live_filter import LiveFilter
from semsafe.control.runtime.live_map_feed import LiveMapFeed
from semsafe.exceptions import InvalidInputError, SceneError
from semsafe.sim.camera import FIXED_POSES, Cameras
from semsafe.sim.evaluate import run_task
from semsafe.sim.map_updates import TruthUpdates
from semsafe.sim.mujoco_scene import place_objects
from semsafe.sim.operators import careless_operator
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.sim.sim_robot import SimRobot
from semsafe.sim.tracked_updates import TrackedUpdates
from semsafe.world.safety_map import safety_map_from_scene
from semsafe.world.scene import load_scene, parse_scene

RATE = 45.0

MOVING = """
name: moving_test
description: a box slides past the held cup; a book arrives; a bowl is taken away
robot: fr3
objects:
  - name: box
    parts: [{shape: box, size: [0.12, 0.12, 0.12], position: [0.45, -0.3, 0.06]}]
    motion:
      - {t: 0.2, offset: [0, 0, 0]}
      - {t: 0.8, offset: [0.0, 0.2, 0], yaw: 0.2}
  - name: book
    parts: [{shape: box, size: [0.2, 0.15, 0.05], position: [0.7, 0.25, 0.025]}]
    present: [0.3, null]
  - name: bowl
    parts: [{shape: cylinder, size: [0.07, 0.06], position: [0.35, 0.35, 0.03]}]
    present: [0.0, 0.3]
held: {name: cup of water, shape: cylinder, size: [0.04, 0.10]}
semantic:
  relations: [[box, above]]
  caution: [box]
  rotation: constrained
"""


# ---------------------------------------------------------------------- scene fields
@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("{t: 0.8, offset", "{t: 0.2, offset", "objects[0].motion[1].t"),
        ("{t: 0.2, offset: [0, 0, 0]}", "{t: -1.0, offset: [0, 0, 0]}", "objects[0].motion[0].t"),
        ("offset: [0.0, 0.2, 0]", "offset: [0.0, 0.2]", "objects[0].motion[1].offset"),
        ("present: [0.3, null]", "present: [0.3, 0.2]", "objects[1].present"),
        ("present: [0.3, null]", "present: [0.3]", "objects[1].present"),
        ("present: [0.3, null]", "present: [-1, 2]", "objects[1].present"),
        ("present: [0.3, null]", "present: [0.3, soon]", "objects[1].present"),
    ],
)
def test_bad_motion_fields_are_one_line_errors(old, new, field):
    assert old in MOVING
    with pytest.raises(SceneError) as err:
        parse_scene(MOVING.replace(old, new), "bad.yaml")
    assert err.value.field == field
    assert str(err.value).startswith(f"bad.yaml: {field}:") and "\n" not in str(err.value)


def test_motion_is_piecewise_linear_and_held_after_the_last_waypoint():
    box = parse_scene(MOVING).object("box")
    for t, offset, yaw in [(0.0, 0.0, 0.0), (0.5, 0.1, 0.1), (0.8, 0.2, 0.2), (5.0, 0.2, 0.2)]:
        o, y = box.motion.pose(t)
        assert np.allclose(o, [0.0, offset, 0.0]) and np.isclose(y, yaw)
    # yaw turns about the vertical through the parts' mean centre at t = 0: the centre only shifts
    assert np.allclose(box.parts_at(0.5)[0].position, [0.45, -0.2, 0.06])
    book, bowl = parse_scene(MOVING).object("book"), parse_scene(MOVING).object("bowl")
    assert not book.motion.is_present(0.29) and book.motion.is_present(0.3) and book.motion.is_present(99)
    assert bowl.motion.is_present(0.0) and not bowl.motion.is_present(0.3)


def test_mocap_bodies_and_the_ground_truth_follow_the_motion():
    scene = parse_scene(MOVING)
    sim = Simulation(SceneSetup(scene))
    m, d = sim.model, sim.data
    for t in (0.0, 0.5, 1.0):
        place_objects(m, d, scene, t)
        mujoco.mj_forward(m, d)
        geom = m.geom("box/part0").id
        assert np.allclose(d.geom_xpos[geom], scene.object("box").parts_at(t)[0].position, atol=1e-9)
    # a sphere where the box is at t = 1 s collides then, not at t = 0; the bowl only before 0.3 s
    kin = sim.setup.kinematics
    q = sim.setup.start_q
    p = kin.compute(q).p_spheres.copy()
    base = sim.truth.check(p[None], q[None], np.zeros((1, kin.dof)), np.array([1.0]))
    assert not base.any()
    for where, t_hit, t_clear in [
        (scene.object("box").parts_at(1.0)[0].position, 1.0, 0.0),
        (np.array([0.35, 0.35, 0.03]), 0.1, 0.5),
    ]:
        moved = p.copy()
        moved[0] = where
        flags = sim.truth.check(
            np.stack([moved, moved]), np.stack([q, q]), np.zeros((2, kin.dof)), np.array([t_hit, t_clear])
        )
        assert flags[0, 1] and not flags[1, 1]


def test_a_batch_of_moving_samples_is_judged_as_each_sample_alone():
    # the ground truth places a moving object once per distinct pose of a batch: grouping the
    # samples must not change a flag (times at rest, in motion, repeated, before it appears)
    scene = parse_scene((SCENE_DIR / "moving_laptop_cup_of_water.yaml").read_text())
    setup = SceneSetup(scene)
    truth, kin = setup.ground_truth(), setup.kinematics
    rng = np.random.default_rng(3)
    q = setup.start_q + rng.normal(0.0, 0.35, (120, kin.dof))
    times = np.concatenate([np.full(40, 1.0), np.linspace(1.5, 5.5, 60), rng.choice([0.0, 3.0, 9.0], 20)])
    p = np.stack([kin.compute(x).p_spheres for x in q])
    batch = truth.check(p, q, np.zeros_like(q), times)
    alone = np.concatenate(
        [
            truth.check(p[k : k + 1], q[k : k + 1], np.zeros((1, kin.dof)), times[k : k + 1])
            for k in range(len(q))
        ]
    )
    assert np.array_equal(batch, alone)
    assert 0 < batch[:, 0].sum() < len(q) and 0 < batch[:, 1].sum() < len(q)


# ---------------------------------------------------------------------- barriers that keep up
def _approach_scene(setup_small, angle: float, gap: float, speed: float, duration: float):
    """A 10 cm cube ``gap`` [m] from the held object's spheres at the start, in direction
    ``angle`` [rad] in the table plane, moving straight at them at ``speed`` [m/s]."""
    kin = setup_small.kinematics
    held = kin.compute(setup_small.start_q).p_spheres[setup_small.held_indices]
    centre = held.mean(axis=0)
    direction = np.array([np.cos(angle), np.sin(angle), 0.0])
    start = centre + direction * (gap + 0.05 + float(kin.radii[setup_small.held_indices].max()))
    travel = -direction * speed * duration
    text = f"""
name: approach
robot: fr3
objects:
  - name: cube
    parts: [{{shape: box, size: [0.1, 0.1, 0.1], position: [{start[0]}, {start[1]}, {start[2]}]}}]
    motion:
      - {{t: 0.0, offset: [0, 0, 0]}}
      - {{t: {duration}, offset: [{travel[0]}, {travel[1]}, 0]}}
held: {{name: cup of water, shape: cylinder, size: [0.04, 0.10]}}
"""
    return parse_scene(text)


@settings(max_examples=8)
@given(
    angle=st.floats(-np.pi, np.pi),
    gap=st.floats(0.08, 0.2),
    speed_fraction=st.floats(0.3, 1.0),
)
def test_an_object_moving_at_its_bound_towards_the_arm_never_touches_it(
    small_setup, angle, gap, speed_fraction
):
    """The cube moves straight at the held object (the worst direction) at up to its declared
    bound; the map is updated every 0.1 s and reaches the filter 50 ms after its view. Every
    1 ms of the arm's motion (u held over each period), no sphere touches the true cube."""
    bound = small_setup.settings.speed_bounds.objects
    duration = 0.6
    scene = _approach_scene(small_setup, angle, gap, speed_fraction * bound, duration)
    setup = SceneSetup(scene, small_setup.settings)
    truth = TruthUpdates(scene, setup.settings.map_period)
    first = _all_moving(safety_map_from_scene(scene, 0.0))
    filt = LiveFilter(
        first, setup.robot, "geometric", RATE, setup.settings, (setup.kinematics, setup.held_indices)
    )
    _drive_clear_of_the_cube(setup, filt, truth, 0.05, duration, seen_as=_all_moving)


def _all_moving(seen):
    """The map ``seen`` with every object marked moving."""
    return replace(seen, objects=tuple(replace(o, moving=True) for o in seen.objects))


def _drive_clear_of_the_cube(setup, filt, truth, latency, duration, seen_as=None, command=None):
    """Run ``filt`` on ``setup``'s arm for ``duration`` [s] at ``RATE``, fed ``truth``'s view
    every period (``seen_as(map)``, default as seen), each ``latency`` [s] after it, with the
    nominal command ``command(state)`` (n,) [rad/s] (default 0), u held over each period; every
    1 ms of the arm's motion, no sphere may touch the scene's true cube."""
    kin, q, dt = setup.kinematics, setup.start_q.copy(), 1.0 / RATE
    cube_of = setup.scene.object("cube").parts_at
    next_capture, in_flight = truth.period, []
    for k in range(int(duration / dt)):
        now = k * dt
        if now >= next_capture:
            seen, _ = truth.capture(None, now)
            in_flight.append((now + latency, seen if seen_as is None else seen_as(seen), now))
            next_capture += truth.period
        for item in [u for u in in_flight if u[0] <= now]:
            filt.update(item[1], item[2], now)
            in_flight.remove(item)
        u_cmd = np.zeros(kin.dof) if command is None else command(kin.compute(q))
        result = filt.step(q, u_cmd, now)
        for s in np.linspace(0.0, dt, 23)[1:]:
            p_spheres = kin.compute(q + result.u_cert * s).p_spheres
            gaps = cube_of(now + s)[0].signed_distance(p_spheres) - kin.radii
            assert gaps.min() > 0.0, (now + s, gaps.min())
        q = q + result.u_cert * dt


def _cube_starting_from_rest(setup_small, angle: float, start: float, speed: float, duration: float):
    """``_approach_scene``'s cube 6 cm from the held object, at rest until ``start`` [s], then
    moving straight at where the held object was at ``speed`` [m/s] until ``duration``."""
    scene = _approach_scene(setup_small, angle, 0.06, speed, duration - start)
    cube = scene.objects[0]
    motion = replace(cube.motion, times=cube.motion.times + start)
    return replace(scene, objects=(replace(cube, motion=motion),))


@pytest.mark.parametrize("angle", [0.0, np.pi])  # the cube ahead of the held object, or behind it
@pytest.mark.parametrize("start", [0.41, 0.47])  # 10 ms after a view (the worst case), or 70 ms
def test_an_object_at_rest_that_starts_towards_the_arm_between_views_never_touches_it(
    small_setup, angle, start
):
    """The operator drives the held object at the cube, which the map sees at rest; between two
    views the cube starts at the held object at the start-up bound (``SpeedBounds.at_rest``),
    seen moving only by the next view, which reaches the filter 30 ms later. Every 1 ms of the
    arm's motion, no sphere touches the true cube: the start-up growth kept the arm that far out
    (a filter with at_rest = 0 lets a cube starting at 0.2 m/s 10 ms after a view touch the arm
    0.53 s in)."""
    bound, duration = small_setup.settings.speed_bounds.at_rest, 0.8
    scene = _cube_starting_from_rest(small_setup, angle, start, bound, duration)
    setup = SceneSetup(scene, small_setup.settings)
    truth = TruthUpdates(scene, setup.settings.map_period, latency=0.03)
    filt = LiveFilter(
        truth.capture(None, 0.0)[0],
        setup.robot,
        "geometric",
        RATE,
        setup.settings,
        (setup.kinematics, setup.held_indices),
    )
    kin = setup.kinematics
    cube_at_rest = scene.object("cube").parts_at(0.0)[0]
    assert (cube_at_rest.signed_distance(kin.compute(setup.start_q).p_spheres) - kin.radii).min() > 0.05
    at_the_cube = 0.3 * np.array([np.cos(angle), np.sin(angle), 0.0])  # [m/s] the held object's velocity

    def command(state):
        J_held = state.J_spheres[setup.held_indices].mean(axis=0)  # (3, n): the held object's centre
        return np.linalg.pinv(J_held) @ at_the_cube

    _drive_clear_of_the_cube(setup, filt, truth, truth.latency, duration, command=command)


def _small_live_filter(small_setup, safety_map=None):
    return LiveFilter(
        safety_map or small_setup.safety_map,
        small_setup.robot,
        "semantic",
        RATE,
        small_setup.settings,
        (small_setup.kinematics, small_setup.held_indices),
    )


def test_an_update_is_swapped_in_at_the_next_step_never_within_one(small_setup):
    filt = _small_live_filter(small_setup)
    filt.latch_orientation(small_setup.start_q)
    q, u = small_setup.start_q, np.zeros(7)
    filt.step(q, u, 0.0)
    rows_before = filt.filter.constraints
    moved = replace(
        small_setup.safety_map,
        objects=tuple(o for o in small_setup.safety_map.objects if o.name != "cup"),
    )
    filt.update(moved, 0.05, 0.06)
    assert filt.filter.constraints is rows_before and filt.swaps == 0  # built, not installed
    filt.step(q, u, 0.07)
    assert filt.swaps == 1 and filt.filter.constraints is not rows_before
    assert not any("/cup/" in name for name in filt.barrier_names)
    assert any("/cup/" in b.name for b in rows_before.barriers)
    filt.update(small_setup.safety_map, 0.01, 0.08)  # an older view than the one in use: ignored
    filt.step(q, u, 0.09)
    assert filt.swaps == 1


def test_a_stale_map_is_reported_grows_and_finally_stops(small_setup):
    filt = _small_live_filter(small_setup)
    filt.latch_orientation(small_setup.start_q)
    q, u = small_setup.start_q, np.zeros(7)
    assert filt.step(q, u, 0.1).status is FilterStatus.OK
    late = filt.settings.stale_after + 0.1
    result = filt.step(q, u, late)
    assert result.status is FilterStatus.STALE_MAP and "old" in result.detail
    # stale: every object is trusted only to its bound, its envelopes grown from the old view
    h_fresh = _min_environment_h(_small_live_filter(small_setup), q)
    assert _min_environment_h(filt, q) < h_fresh
    # so long without a view that the grown envelopes reach the arm: nothing certifies, u = 0
    result = filt.step(q, np.full(7, 0.3), 5.0)
    assert result.status.stopped and not result.u_cert.any()


def _min_environment_h(filt: LiveFilter, q) -> float:
    h, _ = filt.filter.constraints.evaluate(filt.kinematics[0].compute(q))
    names = filt.barrier_names
    return float(min(v for v, n in zip(h, names, strict=True) if n.startswith("environment/laptop")))


def test_a_hand_faster_than_the_arm_is_outpaced_not_a_stop(small_setup):
    """A hand (2 m/s bound) 3 cm outside its envelope grown by what it can move until the next
    update (2 m/s x 0.12 s): no joint speed keeps ahead of it, so the step is certified against
    its grown envelope alone (``outpaced``), and keeps outside it."""
    kin, settings = small_setup.kinematics, small_setup.settings
    held = kin.compute(small_setup.start_q).p_spheres[small_setup.held_indices]
    growth = settings.speed_bounds.people * (settings.map_period + 1.0 / RATE)
    reach = 1.06 * (0.05 + growth + kin.radii.max() + 0.01)  # the grown box's enclosure, y
    at = held[np.argmin(held[:, 1])] - [0.0, 0.03 + reach, 0.0]
    hand = parse_scene(
        f"""
name: hand
robot: fr3
objects:
  - name: hand
    parts: [{{shape: box, size: [0.09, 0.1, 0.03], position: [{at[0]}, {at[1]}, {at[2]}]}}]
held: {{name: cup of water, shape: cylinder, size: [0.04, 0.10]}}
"""
    )
    seen = safety_map_from_scene(hand)
    seen = replace(seen, objects=tuple(replace(o, alive=True) for o in seen.objects))
    filt = _small_live_filter(small_setup, seen)
    filt.latch_orientation(small_setup.start_q)
    result = filt.step(small_setup.start_q, np.zeros(7), 0.0)
    assert result.status is FilterStatus.OUTPACED and not result.status.stopped
    h, G = filt.fallback.constraints.evaluate(kin.compute(small_setup.start_q))
    alpha = np.minimum(4.0 * h, h / filt.filter.dt)
    assert np.all(G @ result.u_cert >= -alpha - 1e-7)


def test_a_step_whose_solver_finds_no_command_is_certified_by_the_grown_envelopes(small_setup, monkeypatch):
    """A solver failure (daqp cycling on a degenerate QP) is not an infeasible QP, but no
    certified command keeps ahead either way: the step falls back on the grown envelopes."""
    filt = _small_live_filter(small_setup)
    filt.latch_orientation(small_setup.start_q)
    inner = filt.filter

    def failed(q, u_cmd):
        return inner.certification.stop(FilterStatus.STOP_SOLVER_FAILED, np.zeros(0), 0.0, "cycling")

    monkeypatch.setattr(inner, "step", failed)
    result = filt.step(small_setup.start_q, np.full(7, 0.2), 0.0)
    assert result.status is FilterStatus.OUTPACED and "(cycling)" in result.detail
    assert np.abs(result.u_cert).max() > 0.0  # the fallback's command, not a stop's zero


def test_only_the_stops_a_live_filter_answers_with_are_logged(small_setup, monkeypatch, caplog):
    """The inner filter's stop that the fallback answers is not logged (it said "sending u = 0"
    while a command went out: 201 such warnings in one run of benchmarks/recovery.py); a stop
    that neither answers is, once for its consecutive steps."""
    filt = _small_live_filter(small_setup)
    filt.latch_orientation(small_setup.start_q)
    inner, fallback = filt.filter, filt.fallback

    def failed(q, u_cmd):
        return inner.certification.stop(FilterStatus.STOP_SOLVER_FAILED, np.zeros(0), 0.0, "cycling")

    monkeypatch.setattr(inner, "step", failed)
    with caplog.at_level(logging.WARNING, logger="semsafe"):
        answered = [filt.step(small_setup.start_q, np.full(7, 0.2), t) for t in (0.0, 0.02)]
        assert [r.status for r in answered] == [FilterStatus.OUTPACED] * 2
        assert not [r.message for r in caplog.records if "sending u = 0" in r.message]
        monkeypatch.setattr(fallback, "step", lambda q, u_cmd: failed(q, u_cmd))
        stopped = [filt.step(small_setup.start_q, np.full(7, 0.2), t) for t in (0.04, 0.06)]
    assert [r.status for r in stopped] == [FilterStatus.STOP_SOLVER_FAILED] * 2
    assert [r.message for r in caplog.records if "sending u = 0" in r.message] == [
        "stop: solver failed: cycling; sending u = 0"
    ]


KNIFE_IN_THE_HANDS_PATH = [1.3177, 1.6449, -2.1544, -0.5774, 1.5368, 1.387, -1.9995]
"""moving_hand_knife: the knife around the reaching hand, the gripper inside the hand's grown
envelope: every outpaced step held the gripper's rows at "no deeper", only u = 0 met them all,
and the arm waited 1.7 s for the hand to pass (safe after 2.17 s; seed 1, start 13 of
``benchmarks/recovery.py``)."""
GRIPPER_IN_THE_HANDS_PATH = [1.2892, 1.5463, -0.834, -0.9248, 1.4194, 3.4534, -0.395]
"""moving_hand_knife: as above, and the hand then ran into the waiting arm (1,083 environment
ms, never safe within 3 s; seed 2, start 16)."""


@pytest.mark.parametrize(
    "start", [KNIFE_IN_THE_HANDS_PATH, GRIPPER_IN_THE_HANDS_PATH], ids=["knife", "gripper"]
)
def test_an_outpaced_arm_inside_a_hands_envelope_is_led_out_of_it_not_held(start):
    scene = replace(load_scene(SCENE_DIR / "moving_hand_knife.yaml"), start_q=np.array(start))
    setup = SceneSetup(scene)
    filt = setup.make_live_filter("semantic", RATE)
    speeds, step = [], filt.step

    def logged(q, u_cmd, now=None):
        result = step(q, u_cmd, now)
        speeds.append(float(np.abs(result.u_cert).sum()))
        return result

    filt.step = logged
    result = Simulation(setup).run(
        lambda t, p, R: np.zeros(6), filt, RATE, 3.0, updates=TruthUpdates(scene, 0.1)
    )
    assert result.start_unsafe and result.recovery_s is not None and result.recovery_s <= 1.5
    assert result.stops == 0 and result.per_kind["environment"] == 0
    assert min(speeds[: int(result.recovery_s * RATE)]) > 0.0  # it never waited on the way out


# ---------------------------------------------------------------------- the tracker
def test_the_tracker_follows_a_moved_object_and_sees_one_arrive_and_one_leave():
    scene = parse_scene(MOVING, "moving_test.yaml")
    sim = Simulation(SceneSetup(scene))
    mujoco.mj_resetData(sim.model, sim.data)
    sim.data.qpos[sim.qadr] = sim.setup.start_q
    place_objects(sim.model, sim.data, scene, 0.0)
    mujoco.mj_forward(sim.model, sim.data)
    # the map at t = 0 with clouds from the fixed cameras' own first frames (their masks)
    cameras = Cameras(sim.model, scene, sim.setup.robot.spheres, FIXED_POSES, shadows=False)
    rng = np.random.default_rng(0)
    frames = [cameras.render(sim.data, i, sim.setup.start_q, rng, str(i), 0.0) for i in range(2)]
    cameras.close()
    clouds = {}
    for f in frames:
        for label, name in f.labels.items():
            clouds.setdefault(name, []).append(f.points(f.masks == label)[0])
    first = safety_map_from_scene(scene, 0.0)
    first = replace(first, objects=tuple(replace(o, points=np.vstack(clouds[o.name])) for o in first.objects))
    tracked = TrackedUpdates(sim, first)
    try:
        for t in np.arange(0.1, 1.25, 0.1):
            place_objects(sim.model, sim.data, scene, t)
            safety_map, seconds = tracked.capture(sim, float(t))
            assert seconds > 0.0
    finally:
        tracked.close()
    score = tracked.score
    assert score.moved == {"box"}
    assert np.median(score.pose_errors) <= 0.01 and score.pose_errors[-1] <= 0.01
    assert [name for name, _ in score.appeared] == ["book"] and score.appeared[0][1] <= 0.5
    assert [name for name, _ in score.removed] == ["bowl"] and score.removed[0][1] <= 0.5
    assert not score.false_appeared and not score.false_removed
    names = {o.name for o in safety_map.objects}
    assert names == {"box", "book"}
    assert not any(r.obj == "bowl" for r in safety_map.regions)


# ---------------------------------------------------------------------- end to end
def test_eval_live_against_once_on_a_dynamic_scene(capsys):
    """The laptop slid under the cup's path: the filter certifying against the map of t = 0
    lets the cup over the laptop where it now is; the live map does not."""
    scene = str(SCENE_DIR / "moving_laptop_cup_of_water.yaml")
    docs = {}
    for updates in ("once", "live"):
        args = [scene, "--episodes", "1", "--modes", "semantic", "--map-updates", updates, "--json"]
        assert main(["eval", *args, "--workers", "1"]) == 0
        docs[updates] = json.loads(capsys.readouterr().out)["scenes"][0]
    once, live = docs["once"], docs["live"]
    assert once["results"]["semantic"]["violating_steps"] > 0
    assert live["results"]["semantic"]["violating_steps"] == 0
    updates = live["map_updates"]
    assert updates["count"] >= 95 and updates["stale_steps"] == 0
    assert (
        0.0 < updates["latency_ms"]["median"] <= updates["latency_ms"]["p95"] <= updates["latency_ms"]["max"]
    )
    assert "map_updates" not in once and once["map_updates_source"] == "once"


def test_a_live_episodes_figures_do_not_depend_on_the_machines_speed(monkeypatch):
    """A map of the truth lands after its declared latency, not the wall clock's: the same
    episode on a machine 1,000 times slower (every clock reading 0.05 s later than the last)
    gives the same steps, statuses and violations."""
    scene = load_scene(SCENE_DIR / "moving_laptop_cup_of_water.yaml")

    def episode() -> tuple:
        setup = SceneSetup(scene)
        r = Simulation(setup).run(
            careless_operator(scene, 3),
            setup.make_live_filter("semantic", RATE),
            RATE,
            3.0,
            updates=TruthUpdates(scene, 0.1),
        )
        return (
            r.filter_steps,
            r.violating_steps,
            r.per_kind,
            r.stops,
            r.recovering_steps,
            r.outpaced_steps,
            r.stale_steps,
            r.tcp_speed_mean,
        )

    fast = episode()
    readings = iter(np.arange(1e6) * 0.05)
    monkeypatch.setattr(time, "perf_counter", lambda: float(next(readings)))
    assert episode() == fast
    with pytest.raises(InvalidInputError, match="latency"):
        TruthUpdates(scene, 0.1, latency=-0.01)


def test_the_simulated_scene_starts_moving_with_the_first_command_not_before():
    """Regression (a loaded machine): the view's set-up took 4 s of the simulated arm's clock,
    and the laptop had slid under the cup before the first command. The scene's time is 0
    until the first command, however long the set-up takes."""
    scene = parse_scene(MOVING)
    with SimRobot(SceneSetup(scene)) as robot:
        box = robot.model.geom("box/part0").id
        at_start = scene.object("box").parts_at(0.0)[0].position
        time.sleep(1.0)  # longer than the box's motion starts (0.2 s) after
        assert robot.scene_time() == 0.0 and robot.scene_time(robot.read().stamp) == 0.0
        with robot._lock:
            assert np.allclose(robot.data.geom_xpos[box], at_start, atol=1e-9)
        before = time.monotonic()
        robot.send_velocity(np.zeros(robot.dof))
        assert before <= robot.started <= time.monotonic()  # the scene's time 0 is the first command's
        # the physics thread may lag the wall clock on a loaded machine: wait for its clock, not ours
        give_up = time.monotonic() + 60.0
        while robot.scene_time() <= 0.3 and time.monotonic() < give_up:
            time.sleep(0.01)
        reading = robot.read()
        assert robot.scene_time(reading.stamp) == reading.stamp - robot.started > 0.3
        with robot._lock:
            assert not np.allclose(robot.data.geom_xpos[box], at_start, atol=1e-3)


def test_the_live_map_feed_captures_on_its_clock_not_the_wall_s():
    """A clock that stands still (a simulation not yet started) gets one view, not one per
    wall period; once it runs, views follow it at once."""
    clock, seen = [0.0], []
    first = safety_map_from_scene(parse_scene(MOVING), 0.0)
    feed = LiveMapFeed(lambda t: seen.append(t) or first, [], lambda: clock[0], period=0.05)
    try:
        deadline = time.monotonic() + 30.0  # the feed's thread may start late on a loaded machine
        while not seen and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(0.5)  # 10 wall periods
        assert seen == [0.0]
        clock[0] = 3.0
        deadline = time.monotonic() + 30.0
        while len(seen) < 2 and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(0.3)  # the clock stands at 3.0 again: no view is due before 3.05
    finally:
        feed.close()
    assert seen == [0.0, 3.0]


def test_view_follows_a_live_map_on_the_simulated_arm(capsys):
    """``semsafe view --map-updates live``: the laptop slides (2-5 s) on the real-time simulated
    arm, a perception thread sends the filters its truth at 10 Hz, the view redraws each map,
    and the run is scored where the laptop was at each step.

    A run whose loop keeps its rate (at least 90 % of its 45 Hz; 97 % beside a campaign on both
    cores) violates nothing. A starved loop (nice 10 beside that campaign: 5-11 Hz) falls
    behind, the arm brakes between its late commands, and the laptop slides on under the cup,
    which no filter can prevent (7-24 violating steps of 34-76): the machine's doing, not the
    filter's, so only the map's path is judged then."""
    scene = str(SCENE_DIR / "moving_laptop_cup_of_water.yaml")
    args = ["view", scene, "--map-updates", "live", "--duration", "7", "--port", "0", "--json"]
    assert main(args) == 0
    doc = json.loads(capsys.readouterr().out)
    if doc["rate_hz"] >= 0.9 * 45.0:  # the loop kept its rate (docstring)
        assert doc["violating_steps"] == 0
    assert doc["map_updates"]["count"] >= 10 and doc["view_maps_shown"] >= 2
    assert main(["view", str(SCENE_DIR), "--map-updates", "live", "--duration", "1"]) != 0
    assert "--map-updates live needs a scene file" in capsys.readouterr().err


def test_a_cup_sliding_on_a_region_boundary_is_held_there_not_routed_across():
    """Regression (seed 1 of the laptop scene): the cup slides along the books' column between it
    and the moved laptop's; a step overshoots the boundary by 2e-5 (gauge). That is the band
    (``SEMANTIC_BAND``): no deeper, soft recovery; a recovery route led the cup across the
    column instead, 63 violating ms."""
    result = run_task(
        str(SCENE_DIR / "moving_laptop_cup_of_water.yaml"), "semantic", 1, 45.0, 10.0, map_updates="live"
    )
    assert result.violating_steps == 0 and result.stale_steps == 0
