"""Filter-step time against scene size: ``semsafe bench --objects N`` for N = 5, 17, 50, 200.

Each scene is a seeded random tabletop (``sim.random_scenes.tabletop_scene``): N objects, a cup
of water held, ``above`` and caution on every object. Prints a Markdown table (the README's)
of the step's median, p99 and max, daqp's own solve median and the barrier rows.

Run: python benchmarks/filter_step_scaling.py [--objects 5 17 50 200] [--steps N] [--seed S]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json

from semsafe.cli.main import main


def bench(objects: int, steps: int, seed: int) -> dict:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        main(["bench", "--objects", str(objects), "--seed", str(seed), "--steps", str(steps), "--json"])
    return json.loads(out.getvalue())


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, nargs="+", default=[5, 17, 50, 200])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print("| objects | barrier rows | QP rows (median) | step median [us] | p99 [us] | max [us] "
          "| daqp solve median [us] | step / solve |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    for n in args.objects:
        d = bench(n, args.steps, args.seed)
        s = d["step_us"]
        print(
            f"| {n} | {d['rows']} | {d['qp_rows_median']:.0f} | {s['median']:.0f} | {s['p99']:.0f} "
            f"| {s['max']:.0f} | {d['daqp_solve_us']['median']:.1f} | {d['step_over_daqp_solve']:.1f} |",
            flush=True,
        )
