"""Unsafe starts: does the filter lead the held object out of a forbidden region, and how fast?

For every shipped scene whose held object has forbidden regions, random configurations are
drawn inside the joint limits until ``--per-scene`` of them put the held object inside a
region (ground truth: the scene file's exact regions, at t = 0) while violating nothing else
(no collision, no self collision, no table contact, no limit). From each, the semantic filter
runs at ``--rate`` with a zero command (the only motion is the recovery) for ``--duration``
seconds; in a scene that moves, a live filter fed the true world every 0.1 s, as ``semsafe
eval --map-updates live`` runs it (a map of t = 0 would not see what moves into the arm).
Printed per scene and overall: the starts, how many became safe, the time to safe (median,
95th percentile, max), the filter's stops and the violations of any other kind on the way out
(all must be 0), and the time to plan an escape route (``EscapeRoute.plan``).

Run: python benchmarks/recovery.py [--per-scene 30] [--rate 45] [--duration 3] [--seed 0] [--scenes NAME]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from semsafe.sim.map_updates import TruthUpdates
from semsafe.sim.rollout import Simulation
from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import shipped_scenes
from semsafe.world.scene import load_scene

LIVE_PERIOD = 0.1
"""[s] How often a moving scene's live filter gets the true world (``semsafe eval``'s default)."""


def unsafe_starts(setup: SceneSetup, count: int, rng: np.random.Generator, tries: int = 200_000) -> list:
    """Up to ``count`` configurations violating semantic constraints only (module doc)."""
    truth, kin, robot = setup.ground_truth(), setup.kinematics, setup.robot
    lo, hi = robot.q_min + 0.05, robot.q_max - 0.05
    found = []
    for _ in range(tries):
        q = rng.uniform(lo, hi)
        flags = truth.check(kin.compute(q).p_spheres[None], q[None], np.zeros((1, kin.dof)))[0]
        if flags[0] and not flags[1:].any():
            found.append(q)
            if len(found) == count:
                break
    return found


def run_scene(path: str, per_scene: int, rate: float, duration: float, seed: int) -> dict:
    scene = load_scene(path)
    setup = SceneSetup(scene)
    starts = unsafe_starts(setup, per_scene, np.random.default_rng(seed))
    times, others, stops, plans = [], 0, 0, []
    for q in starts:
        start_setup = SceneSetup(dataclasses.replace(scene, start_q=q))
        route = start_setup.make_filter("semantic", rate).recovery.route
        t0 = time.perf_counter()
        route.plan(start_setup.kinematics.compute(q))
        plans.append(time.perf_counter() - t0)
        sim, hold = Simulation(start_setup), lambda t, p, R: np.zeros(6)
        if scene.dynamic:
            live = start_setup.make_live_filter("semantic", rate)
            result = sim.run(hold, live, rate, duration, updates=TruthUpdates(scene, LIVE_PERIOD))
        else:
            result = sim.run(hold, start_setup.make_filter("semantic", rate), rate, duration)
        times.append(result.recovery_s)
        others += sum(v for k, v in result.per_kind.items() if k != "semantic")
        stops += result.stops
    return {
        "scene": scene.name,
        "starts": len(starts),
        "times": times,
        "other": others,
        "stops": stops,
        "plans": plans,
    }


def summary(times: list) -> str:
    done = np.array([t for t in times if t is not None])
    if not len(done):
        return f"{'-':>7s} {'-':>7s} {'-':>7s}"
    return f"{np.median(done):7.3f} {np.percentile(done, 95):7.3f} {done.max():7.3f}"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--per-scene", type=int, default=30)
    parser.add_argument("--rate", type=float, default=45.0)
    parser.add_argument("--duration", type=float, default=3.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scenes", default="", help="only the scenes whose name contains this")
    args = parser.parse_args()
    paths = [
        str(p)
        for p in shipped_scenes()
        if args.scenes in p.stem and load_scene(p).held and load_scene(p).semantic.relations
    ]
    with ProcessPoolExecutor(min(os.cpu_count() or 1, len(paths))) as pool:
        rows = list(
            pool.map(
                run_scene,
                paths,
                *zip(*[(args.per_scene, args.rate, args.duration, args.seed)] * len(paths), strict=False),
            )
        )
    print(
        f"{'scene':34s} {'starts':>6s} {'safe':>5s} {'median':>7s} {'p95':>7s} {'max':>7s} [s]  stops other"
    )
    every = []
    for r in rows:
        safe = sum(t is not None for t in r["times"])
        every += r["times"]
        counts = f"{r['stops']:5d} {r['other']:5d}"
        print(f"{r['scene']:34s} {r['starts']:6d} {safe:5d} {summary(r['times'])}      {counts}")
    safe = sum(t is not None for t in every)
    stops, other = sum(r["stops"] for r in rows), sum(r["other"] for r in rows)
    print(f"{'all':34s} {len(every):6d} {safe:5d} {summary(every)}      {stops:5d} {other:5d}")
    plans = 1e3 * np.array([t for r in rows for t in r["plans"][1:]])  # the first compiles
    print(f"escape route planning: median {np.median(plans):.1f} ms, max {plans.max():.1f} ms")


if __name__ == "__main__":
    main()
