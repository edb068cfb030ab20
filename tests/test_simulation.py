"""Ground truth, operators, differential IK and closed-loop MuJoCo episodes."""

from __future__ import annotations

import numpy as np

from semsafe.control.runtime.diff_ik import DifferentialIK
from semsafe.sim.operators import (
    CarelessOperator,
    WaypointOperator,
    careless_operator,
    hazard_boxes,
    object_centres,
)
from semsafe.sim.rollout import Simulation


def test_ground_truth_flags_each_kind(small_setup):
    truth = small_setup.ground_truth()
    kin = small_setup.kinematics
    q = small_setup.start_q
    p = kin.compute(q).p_spheres.copy()
    qd = np.zeros(7)
    assert not truth.check(p[None], q[None], qd[None]).any()
    held = small_setup.held_indices
    over_laptop = p.copy()
    over_laptop[held] = [0.52, 0.25, 0.6]
    flags = truth.check(over_laptop[None], q[None], qd[None])[0]
    assert flags[0] and not flags[1]  # semantic only: well above the laptop
    into_cup = p.copy()
    into_cup[5] = [0.55, -0.05, 0.05]
    assert truth.check(into_cup[None], q[None], qd[None])[0, 1]
    below_table = p.copy()
    below_table[10, 2] = 0.0
    assert truth.check(below_table[None], q[None], qd[None])[0, 1]
    i, j = truth.self_pairs[0]
    touching = p.copy()
    touching[j] = touching[i]
    assert truth.check(touching[None], q[None], qd[None])[0, 2]
    too_far = q.copy()
    too_far[3] = 0.0  # joint 4 upper limit is -0.15
    assert truth.check(p[None], too_far[None], qd[None])[0, 3]
    too_fast = qd.copy()
    too_fast[0] = 3.0
    assert truth.check(p[None], q[None], too_fast[None])[0, 3]


def test_differential_ik_tracks_the_twist_and_posture_stays_in_the_nullspace(small_setup):
    kin = small_setup.kinematics
    q = small_setup.start_q + 0.1
    J = kin.compute(q).J_tcp
    twist = np.array([0.1, -0.05, 0.02, 0.1, 0.0, -0.2])
    plain = DifferentialIK(damping=1e-4)(J, twist, q)
    np.testing.assert_allclose(J @ plain, twist, atol=1e-5)
    with_posture = DifferentialIK(damping=1e-4, q_posture=small_setup.start_q)(J, twist, q)
    np.testing.assert_allclose(J @ with_posture, twist, atol=1e-5)
    assert not np.allclose(plain, with_posture)
    damped = DifferentialIK(q_posture=small_setup.start_q)  # the default damping
    np.testing.assert_allclose(J @ damped(J, twist, q), J @ DifferentialIK()(J, twist, q), atol=1e-9)


def test_careless_operator_is_deterministic_per_seed(small_scene):
    boxes = hazard_boxes(small_scene)
    assert boxes.shape == (4, 2, 3)
    a, b, c = (CarelessOperator(boxes, object_centres(small_scene), seed=s) for s in (1, 1, 2))
    p, R = np.array([0.4, 0.0, 0.4]), np.eye(3)
    ta = [a(k / 45, p, R) for k in range(50)]
    tb = [b(k / 45, p, R) for k in range(50)]
    tc = [c(k / 45, p, R) for k in range(50)]
    np.testing.assert_array_equal(ta, tb)
    assert not np.allclose(ta, tc)


def test_semantic_filter_episode_is_violation_free_and_no_filter_is_not(small_setup):
    sim = Simulation(small_setup)
    unsafe = sim.run(careless_operator(small_setup.scene, 3), None, 45.0, 6.0)
    safe = sim.run(
        careless_operator(small_setup.scene, 3),
        small_setup.make_filter("semantic", 45.0),
        45.0,
        6.0,
    )
    assert unsafe.steps == safe.steps and abs(safe.steps - 6000) <= 22  # 1 kHz physics steps
    assert unsafe.violating_steps > 0
    assert safe.violating_steps == 0 and safe.stops == 0
    assert safe.tcp_speed_mean > 0.03  # the filter did not simply freeze the arm


def test_waypoints_are_reached_through_the_filter(small_setup):
    sim = Simulation(small_setup)
    goal = np.array([0.35, -0.1, 0.35])
    op = WaypointOperator([[0.35, 0.0, 0.4], goal], speed=0.2)
    res = sim.run(op, small_setup.make_filter("semantic", 45.0), 45.0, 5.0)
    q = sim.data.qpos[sim.qadr]
    assert res.violating_steps == 0
    assert np.linalg.norm(small_setup.kinematics.compute(q).p_tcp - goal) < 0.02


def test_velocity_loop_tracks_within_the_tracking_allowance(small_setup):
    """MuJoCo's velocity loop stays within DiscreteMargin.delta_track of ideal q' = u."""
    import mujoco

    sim = Simulation(small_setup)
    filt = small_setup.make_filter("semantic", 45.0)
    kin, m, d = small_setup.kinematics, sim.model, sim.data
    op = careless_operator(small_setup.scene, 2)
    mujoco.mj_resetData(m, d)
    d.qpos[sim.qadr] = small_setup.start_q
    mujoco.mj_forward(m, d)
    worst = 0.0
    for k in range(90):
        q = d.qpos[sim.qadr].copy()
        state = kin.compute(q)
        u = filt.step(q, sim.ik(state.J_tcp, op(k * 0.022, state.p_tcp, state.R_tcp), q)).u_cert
        d.ctrl[:] = u
        for i in range(22):
            mujoco.mj_step(m, d)
            ideal = kin.compute(q + u * (i + 1) * m.opt.timestep).p_spheres
            worst = max(worst, float(np.linalg.norm(d.geom_xpos[sim.sphere_ids] - ideal, axis=1).max()))
    assert worst < filt.margin.delta_track


def test_render_writes_a_picture(small_setup, tmp_path):
    from semsafe.viz.render import render_scene

    path = tmp_path / "scene.png"
    render_scene(small_setup, path, size=(160, 120))  # offscreen EGL is part of the set-up: a failure fails
    from PIL import Image

    image = np.asarray(Image.open(path))
    assert image.shape == (120, 160, 3) and image.std() > 5  # not a blank frame


def test_perceived_geometry_covers_partially_seen_objects_and_their_around_bubbles():
    """From camera-facing clouds only: every object's envelope contains its true surface, and
    the fitted ``around`` region contains every point within the around margin of it."""
    from semsafe.geometry.shapes.surface_sampling import sample_surface
    from semsafe.sim.perceived_geometry import fitted_safety_map
    from semsafe.sim.scenes import shipped_scenes
    from semsafe.world.scene import load_scene

    scene = load_scene(next(p for p in shipped_scenes() if p.stem == "balloons_paper_towel_knife"))
    fitted = fitted_safety_map(scene)
    obstacles, regions = fitted.objects, fitted.regions
    rng = np.random.default_rng(0)
    parts = {o.name: o.parts for o in scene.objects}

    def inside(points, fitted_parts):
        return np.any([p.envelope().gauge(points)[0] <= 1.0 for p in fitted_parts], axis=0)

    for obstacle in obstacles:
        surface = np.vstack([sample_surface(p, 4000, rng)[0] for p in parts[obstacle.name]])
        assert inside(surface, obstacle.parts).all(), obstacle.name
    around = [r for r in regions if r.relation == "around"]
    assert around
    for region in around:
        samples = [sample_surface(p, 4000, rng) for p in parts[region.obj]]
        offsets = rng.uniform(0.0, 0.999 * scene.workspace.around_margin, (len(samples) * 4000, 1))
        bubble = np.vstack([pts for pts, _ in samples]) + offsets * np.vstack([n for _, n in samples])
        assert inside(bubble, region.parts).all(), region.obj
