"""The safe set is forward invariant between samples: random commands from safe starts never
violate the ground truth, checked on the exact piecewise-constant-velocity path."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

SUBSTEPS = 20


def _rollout(setup, filt, q0, commands, rate):
    """Integrate q' = u_cert exactly (constant u over each period); ground truth at substeps."""
    truth = setup.ground_truth()
    kin = filt.kinematics
    q = q0.copy()
    dt = 1.0 / rate
    worst = np.zeros(4, dtype=bool)
    stops = 0
    for u_cmd in commands:
        result = filt.step(q, u_cmd)
        stops += result.status.stopped
        u = result.u_cert
        for k in range(1, SUBSTEPS + 1):
            qk = q + u * dt * k / SUBSTEPS
            p = kin.compute(qk).p_spheres[None]
            worst |= truth.check(p, qk[None], u[None])[0]
        q = q + u * dt
    return worst, stops


@pytest.mark.parametrize("rate", [45.0, 200.0])
@given(seed=st.integers(0, 2**31 - 1), scale=st.floats(0.2, 2.5))
def test_random_commands_never_leave_the_safe_set(small_setup, rate, seed, scale):
    rng = np.random.default_rng(seed)
    filt = small_setup.make_filter("semantic", rate)
    kin, cons = filt.kinematics, filt.constraints
    for _ in range(500):  # a random safe start: every barrier of the filter satisfied
        q0 = small_setup.start_q + rng.normal(scale=0.25, size=7)
        q0 = np.clip(q0, filt.q_lo, filt.q_hi)
        if cons.evaluate(kin.compute(q0))[0].min() >= 0:
            break
    else:
        pytest.fail("no safe start found: the property was not tested")
    filt.latch_orientation(q0)
    n_steps = int(rate * 1.0)
    switch = rng.integers(1, 10, size=n_steps)
    commands, u = [], rng.normal(scale=scale, size=7)
    for k in range(n_steps):
        if k % switch[k] == 0:
            u = rng.normal(scale=scale, size=7)
        commands.append(u)
    violated, stops = _rollout(small_setup, filt, q0, commands, rate)
    assert not violated.any(), f"violated kinds {violated}"
    assert stops == 0  # from a safe start u = 0 is always feasible: a stop would be without cause


def test_without_filter_the_same_commands_do_violate(small_setup):
    """The property is not vacuous: the unfiltered commands break constraints."""
    rng = np.random.default_rng(3)
    truth = small_setup.ground_truth()
    kin = small_setup.kinematics
    hits = 0
    for _ in range(20):
        q = small_setup.start_q.copy()
        u = rng.normal(scale=1.5, size=7)
        for _ in range(45):
            q = q + u / 45.0
            hits += truth.check(kin.compute(q).p_spheres[None], q[None], u[None]).any()
    assert hits > 50
