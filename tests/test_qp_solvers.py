"""Every installed QP backend on the same problems: same solutions, failures wrapped."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from semsafe.control.qp.qp_problem import QPProblem
from semsafe.control.qp.qp_solvers import installed_solvers, solve_qp
from semsafe.exceptions import UnknownNameError

SOLVERS = installed_solvers()


def random_problem(rng: np.random.Generator, m: int) -> QPProblem:
    a = rng.normal(size=(7, 7))
    H = a @ a.T + 2 * np.eye(7)
    G = rng.normal(size=(m, 7))
    b = -rng.uniform(0.0, 1.0, m)  # u = 0 feasible
    return QPProblem(H, rng.normal(size=7) * 3, G, b, -np.ones(7), np.ones(7))


def test_all_backends_are_installed_for_the_tests():
    assert set(SOLVERS) == {"active-set", "daqp", "quadprog", "proxsuite"}


@pytest.mark.parametrize("solver", SOLVERS)
@given(st.integers(0, 2**31 - 1), st.integers(0, 120))
def test_backends_agree_and_satisfy_the_constraints(solver, s, m):
    p = random_problem(np.random.default_rng(s), m)
    ref = solve_qp(p, "daqp")
    sol = solve_qp(p, solver)
    assert ref.success and sol.success
    assert p.violation(sol.x) < 1e-6
    np.testing.assert_allclose(sol.x, ref.x, atol=1e-5)

    # the optimum costs no more than the feasible point u = 0
    def cost(u: np.ndarray) -> float:
        return float(0.5 * u @ p.H @ u + p.f @ u)

    assert cost(sol.x) <= cost(np.zeros(7)) + 1e-9


@pytest.mark.parametrize("solver", SOLVERS)
def test_infeasible_problem_is_reported_not_raised(solver):
    G = np.array([[1.0] + [0.0] * 6, [-1.0] + [0.0] * 6])
    p = QPProblem(2 * np.eye(7), np.zeros(7), G, np.array([0.5, 0.5]), -np.ones(7), np.ones(7))
    sol = solve_qp(p, solver)
    assert not sol.success and sol.x is None


def test_daqp_duals_mark_the_active_row():
    G = np.array([[1.0] + [0.0] * 6, [0.0, 1.0] + [0.0] * 5])
    p = QPProblem(2 * np.eye(7), np.zeros(7), G, np.array([0.5, -0.5]), -np.ones(7), np.ones(7))
    sol = solve_qp(p, "daqp")
    assert sol.x[0] == pytest.approx(0.5)
    assert sol.duals[0] > 0 and sol.duals[1] == pytest.approx(0.0)


def test_unknown_solver_names_the_choices():
    with pytest.raises(UnknownNameError, match="daqp"):
        solve_qp(random_problem(np.random.default_rng(0), 3), "cvxpy")
