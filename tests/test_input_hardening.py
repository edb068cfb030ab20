"""Inputs that once got through the loop's guard (issue 16: items 2, 3, 4 and 8), one test each."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from semsafe.control.qp_problem import QPProblem
from semsafe.control.qp_solvers import installed_solvers, solve_qp
from semsafe.exceptions import (
    DatasetError,
    FrameError,
    InvalidInputError,
    PointCloudError,
    SafetyMapError,
    SceneError,
    UnknownNameError,
)

BAD_INPUTS = [
    [10**400] * 7,  # an int beyond float: OverflowError before
    np.full(7, 1 + 2j),  # complex: the imaginary part was dropped silently
    np.ma.masked_array(np.zeros(7), mask=[True] + [False] * 6),  # the mask was ignored
    ["0.1"] * 7,  # numeric strings were parsed
    np.array(["2020-01-01"] * 7, dtype="datetime64[D]"),
    [True] * 7,
    [None] * 7,
]


@pytest.mark.parametrize("bad", BAD_INPUTS, ids=lambda b: type(np.asarray(b, dtype=object).flat[0]).__name__)
def test_malformed_inputs_stop_the_loop_and_raise_at_the_boundary(small_setup, bad):
    filt = small_setup.make_filter("semantic", 45.0)
    q, u = small_setup.start_q, np.zeros(7)
    for args in ((bad, u), (q, bad)):
        result = filt.step(*args)
        assert result.status == "stop: invalid input" and np.all(result.u_cert == 0.0)
        with pytest.raises(InvalidInputError):
            filt.certify(*args)


def test_outputs_respect_the_speed_cap_outside_the_joint_limits(small_setup):
    """With q beyond a limit the position barrier asked for more than the cap (joint 4 ran at
    -2.69 rad/s, above the FR3's own limit); now every output is within v_limit."""
    filt = small_setup.make_filter("semantic", 45.0)
    spec = filt.kinematics.spec
    rng = np.random.default_rng(3)
    over = 0
    for _ in range(200):
        q = rng.uniform(spec.q_min - 0.5, spec.q_max + 0.5)
        u = rng.normal(0.0, 2.0, 7)
        result = filt.step(q, u)
        over += int(np.any(np.abs(result.u_cert) > filt.v_limit + 1e-9))
        problem, _, _ = filt.build_problem(q, u)
        assert np.all(problem.lb >= -filt.v_limit - 1e-12) and np.all(problem.ub <= filt.v_limit + 1e-12)
        assert np.all(problem.lb <= problem.ub)
    assert over == 0


@pytest.mark.parametrize("magnitude", [1e12, 1e15, 1e300])
def test_huge_commands_are_certified_not_stopped(small_setup, magnitude):
    """u = 0 is feasible, so a huge command must not end as infeasible (it did from 1e15)."""
    filt = small_setup.make_filter("semantic", 45.0)
    result = filt.step(small_setup.start_q, np.full(7, magnitude))
    assert result.status == "ok"
    assert np.all(np.abs(result.u_cert) <= filt.v_limit + 1e-9) and np.abs(result.u_cert).max() > 0.1


@pytest.mark.parametrize("solver", installed_solvers())
def test_infeasibility_comes_from_the_solvers_status_code(solver):
    """x >= 1 and x <= -1 on one row each: daqp (exit flag -1) and quadprog (its exception) prove
    it infeasible; proxsuite, without its infeasibility detection, stops at its iteration limit,
    a failure that is not called infeasible."""
    n = 2
    G = np.array([[1.0, 0.0], [-1.0, 0.0]])
    b = np.array([1.0, 1.0])
    problem = QPProblem(2 * np.eye(n), np.zeros(n), G, b, np.full(n, -10.0), np.full(n, 10.0))
    sol = solve_qp(problem, solver)
    assert not sol.success and sol.x is None
    assert sol.infeasible == (solver != "proxsuite")
    feasible = solve_qp(
        QPProblem(2 * np.eye(n), np.zeros(n), G[:1], b[:1], np.full(n, -10.0), np.full(n, 10.0)), solver
    )
    assert feasible.success and not feasible.infeasible


@pytest.mark.parametrize(
    "error",
    [
        SceneError("a.yaml", "objects[0]", "bad"),
        SafetyMapError("m/safety_map.yaml", "held.size", "bad"),
        UnknownNameError("relation", "over", ("above", "below")),
        PointCloudError("c.ply", "empty"),
        DatasetError("d.yaml", "dev-1", "held", "missing"),
        FrameError("000001", "no pose"),
        InvalidInputError("plain"),
    ],
    ids=lambda e: type(e).__name__,
)
def test_errors_survive_pickling(error):
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is type(error) and str(back) == str(error)
    assert vars(back) == vars(error)
