"""The compiled dual active-set solver against daqp: same optimum, same infeasibility verdicts."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from semsafe.control.certifier.recovery import RECOVERY_PENALTY
from semsafe.control.qp.active_set_qp import INFEASIBLE, OPTIMAL, solve_dense_qp
from semsafe.control.qp.qp_problem import QPProblem
from semsafe.control.qp.qp_solvers import QP_MAX_ITER, QP_TOL, solve_qp
from semsafe.control.qp.row_reduction import optimum_ellipsoid

TOL, MAX_ITER = QP_TOL, QP_MAX_ITER


def solve_both(H, f, G, b, lb, ub):
    c, L_inv, _ = optimum_ellipsoid(H, f)
    x, status = solve_dense_qp(L_inv, c, G, b, lb, ub, TOL, MAX_ITER)
    return x, status, solve_qp(QPProblem(H, f, G, b, lb, ub), "daqp")


def random_problem(rng, n, k, degenerate=False):
    """A feasible problem: x0 inside the box satisfies every row, some rows tight at x0."""
    A = rng.normal(size=(n, n))
    H = A @ A.T + 0.5 * np.eye(n)
    f = rng.normal(size=n) * rng.uniform(0.1, 20.0)
    x0 = rng.uniform(-0.5, 0.5, n)
    G = rng.normal(size=(k, n))
    G /= np.linalg.norm(G, axis=1)[:, None]
    b = G @ x0 - rng.uniform(0.0, 1.0, k) * (rng.uniform(size=k) < 0.7)
    if degenerate and k >= 4:
        G[1], b[1] = G[0], b[0]  # a duplicate row
        G[3], b[3] = 2.0 * G[2], 2.0 * b[2]  # a scaled copy
    return H, f, G, b, x0 - rng.uniform(0.0, 1.0, n), x0 + rng.uniform(0.0, 1.0, n)


@pytest.mark.parametrize("degenerate", [False, True])
def test_random_problems_have_daqps_optimum(degenerate):
    rng = np.random.default_rng(11 + degenerate)
    for trial in range(600):
        n = 7 if trial % 3 else int(rng.integers(1, 10))
        H, f, G, b, lb, ub = random_problem(rng, n, int(rng.integers(0, 150)), degenerate)
        x, status, ref = solve_both(H, f, G, b, lb, ub)
        assert ref.success and status == OPTIMAL
        np.testing.assert_allclose(x, ref.x, rtol=0.0, atol=1e-8)
        assert QPProblem(H, f, G, b, lb, ub).violation(x) < 1e-9


def test_infeasible_problems_are_found_infeasible():
    rng = np.random.default_rng(5)
    n = 7
    for _ in range(200):
        H, f, G, b, lb, ub = random_problem(rng, n, 20)
        g = rng.normal(size=n)
        g /= np.linalg.norm(g)
        G = np.vstack([G, g, -g])  # g x >= 1 and g x <= 0.5
        b = np.concatenate([b, [1.0, -0.5]])
        _, status, ref = solve_both(H, f, G, b, lb, ub)
        assert status == INFEASIBLE and not ref.success and ref.infeasible


def test_a_row_outside_the_box_is_infeasible():
    n = 3
    H, f = 2.0 * np.eye(n), np.zeros(n)
    G, b = np.array([[1.0, 0.0, 0.0]]), np.array([2.0])  # x_0 >= 2 but x_0 <= 1
    _, status, ref = solve_both(H, f, G, b, -np.ones(n), np.ones(n))
    assert status == INFEASIBLE and ref.infeasible


def test_without_rows_the_answer_is_the_clipped_minimiser():
    n = 7
    H, f = 2.0 * np.eye(n), -2.0 * np.linspace(-3.0, 3.0, n)
    x, status, _ = solve_both(H, f, np.zeros((0, n)), np.zeros(0), -np.ones(n), np.ones(n))
    assert status == OPTIMAL
    np.testing.assert_allclose(x, np.clip(np.linspace(-3.0, 3.0, n), -1.0, 1.0), atol=1e-12)


def test_bounds_hold_exactly_on_ill_conditioned_problems():
    """Recovery QPs carry slacks penalised RECOVERY_PENALTY times more than u: the optimum stays inside the
    bounds with no tolerance at all (the filter's speed limits)."""
    rng = np.random.default_rng(8)
    for _ in range(300):
        H, f, G, b, lb, ub = random_problem(rng, 9, 60)
        H[7:, 7:] += 2.0 * RECOVERY_PENALTY * np.eye(2)
        f[:7] = rng.normal(size=7) * 50.0  # far outside the box: several bounds active
        x, status, ref = solve_both(H, f, G, b, lb, ub)
        assert status == OPTIMAL and ref.success
        assert np.all(x >= lb) and np.all(x <= ub)
        np.testing.assert_allclose(x, ref.x, rtol=0.0, atol=1e-7)


def test_a_recovery_qp_with_huge_multipliers_is_solved():
    """A recovery QP the fuzz benchmark met (36 variables, 483 rows, multipliers up to 1e10;
    tests/data/recovery_qp.npz): solved, as quadprog solves it (daqp reports cycling)."""
    data = np.load(Path(__file__).parent / "data" / "recovery_qp.npz")
    H, f, G, b, lb, ub = (data[k] for k in ("H", "f", "G", "b", "lb", "ub"))
    x, status, _ = solve_both(H, f, G, b, lb, ub)
    assert status == OPTIMAL
    problem = QPProblem(H, f, G, b, lb, ub)
    assert problem.violation(x) < 1e-8
    reference = solve_qp(problem, "quadprog")
    np.testing.assert_allclose(x, reference.x, rtol=0.0, atol=1e-4)
