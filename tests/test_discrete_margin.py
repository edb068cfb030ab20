"""DiscreteMargin's bound on a constant-rate path's deviation from straight, against the FR3's
true paths, and the speed it lets a certified command keep."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from semsafe.control.barriers.constraint_builder import Obstacle, build_constraints
from semsafe.control.certifier.safety_filter import FilterStatus, SafetyFilter
from semsafe.geometry.shapes.primitives import Primitive


def _true_deviation(kin, q, u, dt, samples=16) -> float:
    """The largest distance [m] of any sphere from its straight path p + t J u, t in (0, dt]."""
    start = kin.compute(q)
    velocity = np.einsum("sij,j->si", start.J_spheres, u)
    return max(
        float(np.linalg.norm(kin.compute(q + t * u).p_spheres - start.p_spheres - t * velocity, axis=1).max())
        for t in np.linspace(0.0, dt, samples + 1)[1:]
    )


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([1.0 / 45.0, 0.05, 0.1]))
def test_the_bound_holds_on_the_arms_true_paths(small_setup, s, dt):
    """At random states and rates up to the FR3's limits, no sphere strays further than the
    bound, and over periods (0.05, 0.1 s) long enough for the true deviation to be centimetres."""
    kin, spec = small_setup.kinematics, small_setup.robot
    rng = np.random.default_rng(s)
    q = rng.uniform(spec.q_min, spec.q_max)
    u = rng.uniform(-1.0, 1.0, kin.dof) * spec.v_max * rng.uniform(0.1, 1.0)
    state = kin.compute(q)
    bound = small_setup.make_filter("geometric", 45.0).margin.path_deviation(
        state.p_spheres, state.p_joints, kin.hinge_chain_upstream, u, dt
    )
    assert _true_deviation(kin, q, u, dt) <= bound


def test_the_bound_is_tight_enough_to_see_a_wrong_one(small_setup):
    """The bound is not vacuous: over 100 random states and rates at 45 Hz the true deviation
    comes within a factor of 5 of it somewhere (measured: 0.30 of it at most, 0.10 typically),
    so a bound 5 times too small would fail the test above."""
    kin, spec = small_setup.kinematics, small_setup.robot
    margin = small_setup.make_filter("geometric", 45.0).margin
    rng = np.random.default_rng(0)
    ratios = []
    for _ in range(100):
        q = rng.uniform(spec.q_min, spec.q_max)
        u = rng.uniform(-1.0, 1.0, kin.dof) * spec.v_max * rng.uniform(0.1, 1.0)
        state = kin.compute(q)
        bound = margin.path_deviation(state.p_spheres, state.p_joints, kin.hinge_chain_upstream, u, 1 / 45)
        ratios.append(_true_deviation(kin, q, u, 1 / 45) / bound)
    assert 0.2 < max(ratios) <= 1.0


def test_a_wrist_command_keeps_more_than_the_l1_cap(small_setup):
    """Joints 5-7 at the setup's limit of 1.5 rad/s each (4.5 rad/s, over the L1 cap of 3.9 at
    45 Hz) move points a few decimetres from their axes: their path stays within delta_dt, so
    the command passes unscaled; every joint at 1.5 rad/s is scaled, to no less than the L1 cap
    and with its path within delta_dt."""
    filt = small_setup.make_filter("geometric", 45.0)
    q = small_setup.start_q
    wrist = np.array([0.0, 0.0, 0.0, 0.0, 1.5, 1.5, 1.5])
    assert np.abs(wrist).sum() > filt.speed_cap
    result = filt.certify(q, wrist)
    assert result.status is FilterStatus.OK and not result.scaled
    np.testing.assert_allclose(result.u_cert, wrist, atol=1e-9)
    scaled = filt.certify(q, np.full(7, 1.5))
    assert scaled.scaled and np.abs(scaled.u_cert).sum() >= filt.speed_cap - 1e-9
    state = filt.kinematics.compute(q)
    deviation = filt.margin.path_deviation(
        state.p_spheres, state.p_joints, filt.kinematics.hinge_chain_upstream, scaled.u_cert, filt.dt
    )
    assert deviation <= filt.margin.delta_dt * (1 + 1e-9)


def test_where_an_object_moves_the_cap_is_the_l1_one(small_setup):
    """A filter with a moving object's rows (a box 1 m behind the robot at 0.5 m/s, far from
    any sphere) scales the wrist command that passes unscaled where nothing moves down to the
    L1 cap (``Certification.own_cap``)."""
    box = Primitive("box", (0.1, 0.1, 0.1), np.array([-1.0, 0.0, 0.5]), np.eye(3))
    kin, held = small_setup.kinematics, small_setup.held_indices
    wrist = np.array([0.0, 0.0, 0.0, 0.0, 1.5, 1.5, 1.5])
    q = small_setup.start_q
    l1 = {}
    for speed in (0.0, 0.5):
        filt = SafetyFilter(kin, build_constraints(kin, held, [Obstacle("box", [box], speed)]), 45.0)
        result = filt.certify(q, wrist)
        assert result.status is FilterStatus.OK
        l1[speed] = np.abs(result.u_cert).sum()
    assert l1[0.0] == pytest.approx(wrist.sum())
    assert l1[0.5] == pytest.approx(filt.speed_cap)
