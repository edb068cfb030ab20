"""Filter-step time against scene size: ``semsafe bench --objects N`` for N = 5, 17, 50, 200.

Each scene is a seeded random tabletop (``sim.random_scenes.tabletop_scene``): N objects, a cup
of water held, ``above`` and caution on every object. Prints a Markdown table (the README's)
of the barrier rows, the rows the broad phase skips and the QP keeps, the step's median, p99
and max over ``--timed-steps`` steps (the recorded states cycled), daqp's own solve median and
the step's ratio to it.

Run: python benchmarks/filter_step_scaling.py [--objects 5 17 50 200] [--steps N]
     [--timed-steps N] [--seed S]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json

from semsafe.cli.main import main


def bench(objects: int, steps: int, timed_steps: int, seed: int) -> dict:
    out = io.StringIO()
    argv = ["bench", "--objects", str(objects), "--seed", str(seed), "--steps", str(steps)]
    with contextlib.redirect_stdout(out):
        main([*argv, "--timed-steps", str(timed_steps), "--json"])
    return json.loads(out.getvalue())


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, nargs="+", default=[5, 17, 50, 200])
    parser.add_argument("--steps", type=int, default=3000, help="closed-loop states recorded")
    parser.add_argument("--timed-steps", type=int, default=100_000, help="steps timed (states cycled)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print("| objects | barrier rows | skipped (median) | QP rows (median) | step median [us] | p99 [us] "
          "| max [us] | daqp solve median [us] | step / solve |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    for n in args.objects:
        d = bench(n, args.steps, args.timed_steps, args.seed)
        s = d["step_us"]
        print(
            f"| {n} | {d['rows']} | {d['broad_phase_skipped_median']:.0f} | {d['qp_rows_median']:.0f} "
            f"| {s['median']:.0f} | {s['p99']:.0f} | {s['max']:.0f} | {d['daqp_solve_us']['median']:.1f} "
            f"| {d['step_over_daqp_solve']:.1f} |",
            flush=True,
        )
