"""QP backends on random filter-shaped problems: 7 variables, 20 to 300 rows, u = 0 feasible.

Prints the median and p99 solve time of every installed backend and its largest deviation
from daqp's solution. Run: python benchmarks/qp_solvers.py
"""

from __future__ import annotations

import numpy as np

from semsafe.control.qp.qp_problem import QPProblem
from semsafe.control.qp.qp_solvers import installed_solvers, solve_qp


def problem(rng: np.random.Generator, m: int) -> QPProblem:
    a = rng.normal(size=(7, 7))
    G = rng.normal(size=(m, 7))
    G /= np.linalg.norm(G, axis=1, keepdims=True)
    return QPProblem(
        a @ a.T * 0.1 + 2 * np.eye(7),
        rng.normal(size=7) * 2,
        G,
        -rng.uniform(0.0, 0.5, m),
        -np.full(7, 1.5),
        np.full(7, 1.5),
    )


def main() -> None:
    rng = np.random.default_rng(0)
    print(f"{'rows':>5s} {'backend':10s} {'median [us]':>12s} {'p99 [us]':>10s} {'max |x - x_daqp|':>17s}")
    for m in (20, 50, 100, 200, 300):
        problems = [problem(rng, m) for _ in range(200)]
        refs = [solve_qp(p, "daqp").x for p in problems]
        for name in installed_solvers():
            sols = [solve_qp(p, name) for p in problems]
            times = np.array([s.solve_time for s in sols]) * 1e6
            err = max(
                float(np.max(np.abs(s.x - r))) if s.success else np.inf
                for s, r in zip(sols, refs, strict=True)
            )
            print(f"{m:5d} {name:10s} {np.median(times):12.1f} {np.percentile(times, 99):10.1f} {err:17.2e}")


if __name__ == "__main__":
    main()
