"""SafetyFilter: minimal intervention, the safety rules of the loop, row reduction exactness,
caution and rotation behaviour, the discrete-time margin."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from semsafe.control.barriers import fixed_spheres
from semsafe.control.certifier.safety_filter import FilterStatus
from semsafe.control.qp.qp_problem import QPProblem
from semsafe.control.qp.qp_solvers import solve_qp
from semsafe.exceptions import InvalidInputError
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.sim.scene_setup import SceneSetup
from semsafe.world.scene import parse_scene

seed = st.integers(0, 2**31 - 1)


@pytest.fixture(scope="module")
def filt(small_setup):
    f = small_setup.make_filter("semantic", 45.0)
    f.latch_orientation(small_setup.start_q)
    return f


def test_a_safe_slow_command_passes_unchanged(small_setup):
    free = small_setup.make_filter("geometric", 45.0)
    u_cmd = np.array([0.02, 0.0, 0.0, 0.0, 0.0, 0.01, 0.0])
    res = free.certify(small_setup.start_q, u_cmd)
    assert res.status is FilterStatus.OK
    np.testing.assert_allclose(res.u_cert, u_cmd, atol=1e-9)


@given(seed)
def test_solution_equals_the_unreduced_qp(filt, small_setup, s):
    """Dropping provably redundant rows does not change the optimum."""
    rng = np.random.default_rng(s)
    q = small_setup.start_q + rng.normal(scale=0.2, size=7)
    u_cmd = rng.normal(scale=1.0, size=7)
    problem, h, _ = filt.build_problem(q, u_cmd)
    res = filt.certify(q, u_cmd)
    if h.min() < 0 or res.status.stopped:
        return
    norms = np.linalg.norm(problem.G, axis=1)
    keep = norms > 1e-9
    full = QPProblem(
        problem.H,
        problem.f,
        problem.G[keep] / norms[keep, None],
        problem.b[keep] / norms[keep],
        problem.lb,
        problem.ub,
    )
    ref = solve_qp(full, "daqp")
    assert ref.success
    u_ref = ref.x
    l1 = np.abs(u_ref).sum()
    if l1 > filt.speed_cap:
        u_ref = u_ref * filt.certification.speed_scale(q, u_ref, l1)
    np.testing.assert_allclose(res.u_cert, u_ref, atol=1e-7)


@given(seed)
def test_certified_command_satisfies_every_barrier_condition(filt, small_setup, s):
    rng = np.random.default_rng(s)
    q = small_setup.start_q + rng.normal(scale=0.2, size=7)
    u_cmd = rng.normal(scale=2.0, size=7)
    problem, _, _ = filt.build_problem(q, u_cmd)
    res = filt.certify(q, u_cmd)
    assert np.all(np.isfinite(res.u_cert))
    if res.status.stopped:
        assert np.all(res.u_cert == 0.0)
        # A stop needs a cause: no u satisfies the rows (checked by another exact backend).
        assert res.status is FilterStatus.STOP_INFEASIBLE
        assert not solve_qp(problem, "quadprog").success
        return
    lhs = problem.G @ res.u_cert
    holding = problem.b <= 0.0
    assert np.all(lhs[holding] >= problem.b[holding] - 1e-7)
    # Rows already violated (b > 0) still recover, possibly slowed by the speed cap.
    assert np.all(lhs[~holding] > 0.0)
    inside = (problem.lb <= 0.0) & (problem.ub >= 0.0)  # else a joint recovers from its limit
    u = res.u_cert
    assert np.all(u[inside] >= problem.lb[inside] - 1e-9) and np.all(u[inside] <= problem.ub[inside] + 1e-9)
    assert np.all(u[problem.lb > 0.0] > 0.0) and np.all(u[problem.ub < 0.0] < 0.0)
    state = filt.kinematics.compute(q)
    upstream = filt.kinematics.hinge_chain_upstream
    deviation = filt.margin.path_deviation(state.p_spheres, state.p_joints, upstream, u, filt.dt)
    assert np.abs(u).sum() <= filt.speed_cap + 1e-9 or deviation <= filt.margin.delta_dt * (1 + 1e-9)


def test_bad_input_raises_at_the_boundary_and_stops_in_the_loop(filt, small_setup):
    q = small_setup.start_q
    for bad_q, bad_u in (
        (np.full(7, np.nan), np.zeros(7)),
        (q, np.array([np.inf] + [0] * 6)),
        (q[:6], np.zeros(7)),
    ):
        with pytest.raises(InvalidInputError):
            filt.certify(bad_q, bad_u)
        res = filt.step(bad_q, bad_u)
        assert res.status is FilterStatus.STOP_INVALID_INPUT
        assert np.all(res.u_cert == 0.0)


def test_a_start_inside_an_obstacle_recovers_no_deeper_and_reports_the_base(caplog, monkeypatch):
    """The arm inside a 1.4 m block violates every row of it. Each is held at "no deeper" (u = 0
    satisfies it), so this is a recovery, not a stop; the base's rows, which no joint can change
    and which used to make the QP infeasible, are left out and reported once."""
    scene = parse_scene("""
name: trapped
objects:
  - name: block
    parts: [{shape: box, size: [1.4, 1.4, 1.4], position: [0.3, 0.0, 0.5]}]
held: null
""")
    setup = SceneSetup(scene)
    monkeypatch.setattr(fixed_spheres, "_reported", set())  # once per process: this test's own
    with caplog.at_level(logging.WARNING, logger="semsafe"):  # whatever a --quiet run left
        f = setup.make_filter("geometric", 45.0)
    assert [r.message for r in caplog.records if "overlaps the robot's base" in r.message] == [
        "the block's envelope overlaps the robot's base (link0) by 60.8 cm: move the block or check "
        "its envelope (those rows are left out; the filter certifies the rest)"
    ]
    q = setup.start_q
    res = f.step(q, np.ones(7))
    assert res.status is FilterStatus.RECOVERING and res.h.min() < 0
    h, G = f.constraints.evaluate(f.kinematics.compute(q))
    violated = h < 0.0
    assert (
        violated.sum() > 10 and (G[violated] @ res.u_cert >= -1e-8).all()  # to the QP's tolerance
    )


def test_active_constraints_are_named_when_pushing_into_the_table(small_setup):
    f = small_setup.make_filter("geometric", 45.0)
    kin = f.kinematics
    q = small_setup.start_q.copy()
    down = np.array([0, 0, -0.5, 0, 0, 0])
    for _ in range(200):
        state = kin.compute(q)
        u_cmd = np.linalg.pinv(state.J_tcp) @ down
        res = f.certify(q, u_cmd)
        q = q + res.u_cert / 45.0
    assert res.status is FilterStatus.OK
    assert any(name.startswith(("table/", "environment/", "self/", "limit/")) for name in res.active)
    tcp_z = kin.compute(q).p_tcp[2]
    assert tcp_z > 0.05  # it never went through the table (held cup radius + margin)


def _approach_speed(setup: SceneSetup, caution: bool) -> float:
    """Speed [m/s] of the TCP toward a box about 7 cm away, under a 1 m/s command."""
    obj = Primitive("box", (0.1, 0.1, 0.1), np.array([0.52, 0.0, 0.45]), np.eye(3))
    from semsafe.control.barriers.constraint_builder import Obstacle, build_constraints
    from semsafe.control.certifier.safety_filter import SafetyFilter

    cons = build_constraints(
        setup.kinematics,
        setup.held_indices,
        [Obstacle("box", [obj])],
        caution=frozenset({"box"}) if caution else frozenset(),
    )
    f = SafetyFilter(setup.kinematics, cons, 45.0)
    q = setup.start_q
    state = setup.kinematics.compute(q)
    toward = obj.position - state.p_tcp
    toward /= np.linalg.norm(toward)
    u_cmd = np.linalg.pinv(state.J_tcp) @ np.concatenate([toward * 1.0, np.zeros(3)])
    res = f.certify(q, u_cmd)
    return float(toward @ state.J_tcp[:3] @ res.u_cert)


def test_caution_slows_the_approach(small_setup):
    assert _approach_speed(small_setup, caution=True) < 0.5 * _approach_speed(small_setup, caution=False)


def test_rotation_cost_damps_commanded_rotation(small_setup):
    with_rot = small_setup.make_filter("semantic", 45.0)
    without = small_setup.make_filter("geometric", 45.0)
    q = small_setup.start_q
    state = with_rot.kinematics.compute(q)
    u_cmd = np.linalg.pinv(state.J_tcp) @ np.array([0, 0, 0, 0.8, 0.0, 0.0])
    for f in (with_rot, without):
        f.latch_orientation(q)
    w_on = np.linalg.norm(state.J_tcp[3:] @ with_rot.certify(q, u_cmd).u_cert)
    w_off = np.linalg.norm(state.J_tcp[3:] @ without.certify(q, u_cmd).u_cert)
    assert w_off > 0.7 and w_on < 0.2 * w_off


def test_rate_and_gain_validation(small_setup):
    from semsafe.control.certifier.safety_filter import SafetyFilter

    f = small_setup.make_filter("semantic", 45.0)
    with pytest.raises(InvalidInputError):
        SafetyFilter(f.kinematics, f.constraints, rate_hz=0.0)
    with pytest.raises(InvalidInputError):
        SafetyFilter(f.kinematics, f.constraints, max_joint_speed=-1.0)
    fast = SafetyFilter(f.kinematics, f.constraints, rate_hz=1000.0)
    assert fast.speed_cap > f.speed_cap  # the discrete-time cap loosens with the rate
