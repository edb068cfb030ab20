"""Fuzz ``SafetyFilter.step`` with random and malformed inputs (prints counts only).

Each call draws q and u_cmd from one of several generators: well-formed states inside and
outside the joint limits, huge and tiny magnitudes, NaN and infinity, wrong shapes and dtypes
(complex, strings, objects, booleans, masked arrays), and Python integers beyond float. The
loop's promise is checked on every call: no exception, a finite u_cert of shape (n,), and
|u_cert_j| <= v_limit_j. Printed: calls, exceptions, non-finite outputs, outputs over a limit,
statuses, and the calls per second.

Run: python benchmarks/fuzz_filter.py [--calls 1000000] [--workers 2] [--scene NAME] [--seed 0]
"""

from __future__ import annotations

import argparse
import logging
import os
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from semsafe.sim.scene_setup import SceneSetup
from semsafe.sim.scenes import SCENE_DIR
from semsafe.world.scene import load_scene


def draw(rng: np.random.Generator, n: int, q_min: np.ndarray, q_max: np.ndarray):
    """One (q or u) input of a random kind."""
    kind = int(rng.integers(12))
    if kind == 0:
        return rng.uniform(q_min, q_max)
    if kind == 1:
        return rng.uniform(q_min - 1.0, q_max + 1.0)
    if kind == 2:
        return rng.normal(0.0, 1.0, n) * 10.0 ** rng.uniform(-300, 300)
    if kind == 3:
        x = rng.normal(0.0, 1.0, n)
        x[rng.integers(n)] = rng.choice([np.nan, np.inf, -np.inf])
        return x
    if kind == 4:
        return rng.normal(0.0, 1.0, int(rng.integers(0, 2 * n + 2)))
    if kind == 5:
        return rng.normal(0.0, 1.0, (n, 1))
    if kind == 6:
        return rng.normal(0.0, 1.0, n) + 1j * rng.normal(0.0, 1.0, n)
    if kind == 7:
        return [str(v) for v in rng.normal(0.0, 1.0, n)]
    if kind == 8:
        return [10**400] * n
    if kind == 9:
        return np.ma.masked_array(rng.normal(0.0, 1.0, n), mask=rng.random(n) < 0.5)
    if kind == 10:
        return rng.random(n) < 0.5
    return [None, "a", {}][int(rng.integers(3))]


def run(scene_name: str, calls: int, seed: int) -> dict:
    logging.disable(logging.WARNING)
    setup = SceneSetup(load_scene(SCENE_DIR / f"{scene_name}.yaml"))
    filt = setup.make_filter("semantic", 45.0)
    n, spec = filt.kinematics.dof, filt.kinematics.spec
    rng = np.random.default_rng(seed)
    exceptions, nonfinite, over = Counter(), 0, 0
    statuses: Counter = Counter()
    t0 = time.perf_counter()
    for _ in range(calls):
        q = (
            draw(rng, n, spec.q_min, spec.q_max)
            if rng.random() < 0.5
            else rng.uniform(spec.q_min, spec.q_max)
        )
        u = draw(rng, n, spec.q_min, spec.q_max) if rng.random() < 0.5 else rng.normal(0.0, 1.0, n)
        try:
            result = filt.step(q, u)
        except Exception as exc:  # the promise is that this never happens
            exceptions[type(exc).__name__] += 1
            continue
        statuses[result.status.value] += 1
        out = result.u_cert
        if out.shape != (n,) or not np.all(np.isfinite(out)):
            nonfinite += 1
        elif np.any(np.abs(out) > filt.v_limit + 1e-9):
            over += 1
    return {
        "calls": calls,
        "exceptions": exceptions,
        "nonfinite": nonfinite,
        "over": over,
        "statuses": statuses,
        "seconds": time.perf_counter() - t0,
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--calls", type=int, default=1_000_000)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--scene", default="cluttered_desk")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    share = [args.calls // args.workers + (k < args.calls % args.workers) for k in range(args.workers)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        parts = list(
            pool.map(run, [args.scene] * args.workers, share, [args.seed + k for k in range(args.workers)])
        )
    wall = time.perf_counter() - t0
    exceptions = sum((p["exceptions"] for p in parts), Counter())
    statuses = sum((p["statuses"] for p in parts), Counter())
    print(
        f"scene {args.scene}: {sum(p['calls'] for p in parts)} calls in {wall:.0f} s ({args.workers} workers)"
    )
    print(f"exceptions: {sum(exceptions.values())} {dict(exceptions)}")
    print(f"non-finite or wrong-shaped outputs: {sum(p['nonfinite'] for p in parts)}")
    print(f"outputs over a joint speed limit: {sum(p['over'] for p in parts)}")
    print(f"statuses: {dict(statuses.most_common())}")


if __name__ == "__main__":
    main()
