"""``semsafe bench [--scene FILE | --objects N [--seed S]]``: filter-step timings on a scene.

The scene is the cluttered 17-object desk, a scene file, or a seeded random tabletop of N
objects with a cup of water held and ``above`` + caution on every object
(``sim.random_scenes.tabletop_scene``).

States come from closed-loop careless-operator episodes under the semantic filter, so the
active sets are realistic. The whole step is timed over the recorded states in order, as a
control loop runs it (cycled to ``--timed-steps`` for a long run's max); then each phase alone
over the same states (kinematics, the QP's cost and bounds, the rows: broad phase, rows and
reduction in the row pass, and daqp's call); then every installed QP backend on the same
reduced problems, compared with daqp's solution.
"""

from __future__ import annotations

import argparse
import gc
import time

import numpy as np

from semsafe.cli.report import print_json
from semsafe.control.qp.daqp_adapter import DaqpAdapter
from semsafe.control.qp.qp_problem import QPProblem
from semsafe.control.qp.qp_solvers import installed_solvers, solve_qp
from semsafe.control.qp.row_reduction import reduce_rows
from semsafe.sim.operators import careless_operator
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.scene import load_scene

BENCH_SCENE = SCENE_DIR / "cluttered_desk.yaml"


def record_states(sim: Simulation, rate_hz: float, steps: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(q, u_cmd) pairs seen by the semantic filter in careless episodes (seeds 0, 1, ...)."""
    filt = sim.setup.make_filter("semantic", rate_hz)
    states: list[tuple[np.ndarray, np.ndarray]] = []
    seed = 0
    while len(states) < steps:
        operator = careless_operator(sim.setup.scene, seed)
        sim.run(operator, filt, rate_hz, min(10.0, steps / rate_hz), record=states)
        seed += 1
    return states[:steps]


def _stats(samples_s: list[float]) -> dict[str, float]:
    us = np.asarray(samples_s) * 1e6
    return {"median": float(np.median(us)), "p99": float(np.percentile(us, 99)), "max": float(us.max())}


def bench_scene(args: argparse.Namespace):
    """The scene ``args`` name (module doc)."""
    if args.objects is not None:
        from semsafe.sim.random_scenes import tabletop_scene

        return tabletop_scene(args.objects, args.seed)
    return load_scene(args.scene or BENCH_SCENE)


def _timed(fn, states: list[tuple[np.ndarray, np.ndarray]]) -> list[float]:
    times = []
    for q, u_cmd in states:
        t0 = time.perf_counter()
        fn(q, u_cmd)
        times.append(time.perf_counter() - t0)
    return times


def doc_ratio(step_s: list[float], solve_median_us: float) -> float:
    """Step median over daqp's own solve median on the same problems."""
    return round(float(np.median(step_s)) * 1e6 / max(solve_median_us, 1e-9), 2)


def _phases(filt, states) -> tuple[dict[str, list[float]], list[QPProblem], int, list[int]]:
    """Each phase of the step timed alone on every state: kinematics, the QP's cost and bounds,
    the rows (the compiled row pass; the general path's evaluation and reduction where the pass hands
    over) and daqp's call on the reduced problem. Also the reduced problems, the number of
    states the general path took, and the rows the broad phase skipped per compiled step."""
    kin, times = filt.kinematics, {"kinematics": [], "setup": [], "rows": [], "solve": []}
    problems, general, skipped = [], 0, []
    daqp, problem_of = DaqpAdapter(kin.dof, len(filt.constraints)), filt.problem
    for q, u_cmd in states:
        t0 = time.perf_counter()
        state = kin.compute(q)
        t1 = time.perf_counter()
        setup = problem_of.setup(state, u_cmd, filt.R_des)
        t2 = time.perf_counter()
        k = problem_of.reduced(state, setup)
        if k >= 0:
            rows, rhs = problem_of.row_buffers.rows[:k], problem_of.row_buffers.rhs[:k]
            skipped.append(int(np.isnan(problem_of.row_buffers.h).sum()))
        else:
            problem, _, ell = problem_of.full(state, setup)
            c, L_inv, r = ell if ell is not None else (np.zeros(kin.dof), np.eye(kin.dof), 0.0)
            _, rows, rhs, _ = reduce_rows(
                problem.G, problem.b, setup.lb, setup.ub, c, L_inv, r, ell is not None
            )
            general += 1
        t3 = time.perf_counter()
        daqp.solve(setup.H, setup.f, rows, rhs, setup.lb, setup.ub)
        t4 = time.perf_counter()
        for key, dt in zip(times, (t1 - t0, t2 - t1, t3 - t2, t4 - t3), strict=True):
            times[key].append(dt)
        problems.append(QPProblem(setup.H, setup.f, rows.copy(), rhs.copy(), setup.lb, setup.ub))
    return times, problems, general, skipped


def run_bench(args: argparse.Namespace) -> int:
    """Time the filter on recorded states; print a table or JSON."""
    setup = SceneSetup(bench_scene(args))
    states = record_states(Simulation(setup), args.rate, args.steps)
    filt = setup.make_filter("semantic", args.rate)
    assert filt is not None
    filt.latch_orientation(setup.start_q)
    timed = [states[k % len(states)] for k in range(args.timed_steps or len(states))]
    kept, stops = [], 0  # only counts: a loop keeps no results, and holding them costs memory

    def step(q: np.ndarray, u: np.ndarray) -> None:
        nonlocal stops
        result = filt.step(q, u)
        kept.append(result.rows)
        stops += result.status.stopped

    gc.collect()
    gc.freeze()  # as ``CertifiedLoop.run`` does
    t_step = _timed(step, timed)
    gc.unfreeze()
    _phases(filt, states[:1])  # loads the kernels the loop itself does not call from Python
    phases, reduced_problems, general, skipped = _phases(filt, states)
    solvers = {}
    for name in installed_solvers():
        times, errors, failures = [], [], 0
        for p in reduced_problems:
            ref = solve_qp(p, "daqp")
            sol = solve_qp(p, name)
            times.append(sol.solve_time)
            if sol.success and ref.success:
                errors.append(float(np.max(np.abs(sol.x - ref.x))))
            else:
                failures += 1
        solvers[name] = {
            "solve_us": _stats(times),
            "max_abs_diff_to_daqp": float(max(errors, default=0.0)),
            "failures": failures,
        }
    doc = {
        "scene": setup.scene.name,
        "objects": len(setup.scene.objects),
        "rate_hz": args.rate,
        "samples": len(states),
        "timed_steps": len(timed),
        "rows": len(filt.constraints),
        "qp_rows_median": float(np.median(kept)),
        "general_path_steps": general,
        "broad_phase_skipped_median": float(np.median(skipped)) if skipped else 0.0,
        "stops": stops,
        "step_us": _stats(t_step),
        **{f"{key}_us": _stats(v) for key, v in phases.items()},
        "daqp_solve_us": solvers["daqp"]["solve_us"],
        "step_over_daqp_solve": doc_ratio(t_step, solvers["daqp"]["solve_us"]["median"]),
        "solvers": solvers,
    }
    if args.json:
        print_json(doc)
        return 0
    print(
        f"scene {doc['scene']} ({doc['objects']} objects), {doc['rows']} barrier rows "
        f"(median {doc['broad_phase_skipped_median']:.0f} skipped by the broad phase, "
        f"{doc['qp_rows_median']:.0f} in the QP), {len(states)} states ({general} on the general "
        f"path), {len(timed)} steps timed"
    )
    print(f"{'phase':24s} {'median [us]':>12s} {'p99 [us]':>10s} {'max [us]':>10s}")
    for key, label in (
        ("kinematics_us", "kinematics"),
        ("setup_us", "QP cost and bounds"),
        ("rows_us", "rows (row pass)"),
        ("solve_us", "daqp call"),
        ("daqp_solve_us", "daqp's own solve"),
        ("step_us", "whole filter step"),
    ):
        s = doc[key]
        print(f"{label:24s} {s['median']:12.1f} {s['p99']:10.1f} {s['max']:10.1f}")
    print(f"step median / daqp solve median: {doc['step_over_daqp_solve']:.1f}")
    header = ("QP backend", "median [us]", "p99 [us]", "max |x - x_daqp|", "failures")
    print("\n{:12s} {:>12s} {:>10s} {:>18s} {:>9s}".format(*header))
    for name, s in solvers.items():
        print(
            f"{name:12s} {s['solve_us']['median']:12.1f} {s['solve_us']['p99']:10.1f} "
            f"{s['max_abs_diff_to_daqp']:18.2e} {s['failures']:9d}"
        )
    return 0
