"""The filter step of this tree beside another checkout's, back to back in one run.

For each scene size, ``semsafe bench --objects N --json`` (``filter_step_scaling``) runs in a
fresh process for this tree and for the other one (``--other SRC``, a checkout's ``src``
folder, e.g. from ``git worktree add /tmp/old COMMIT``), alternately, ``--rounds`` times; the
table gives each tree's step median (the median over rounds of each run's median) and the
ratio. Both trees compile into their own caches before the first timed round.

Run: python benchmarks/step_time_beside.py --other /tmp/old/src [--objects 5 17 50]
     [--rounds 3] [--steps N] [--timed-steps N]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parents[1] / "src"


def bench(src: Path, objects: int, steps: int, timed_steps: int) -> dict:
    argv = [
        "bench",
        "--objects",
        str(objects),
        "--steps",
        str(steps),
        "--timed-steps",
        str(timed_steps),
        "--json",
    ]
    code = f"import sys; from semsafe.cli.main import main; sys.exit(main({argv!r}))"
    env = {**os.environ, "PYTHONPATH": str(src)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--other", type=Path, required=True, help="the other checkout's src folder")
    parser.add_argument("--objects", type=int, nargs="+", default=[5, 17, 50])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--steps", type=int, default=3000, help="closed-loop states recorded")
    parser.add_argument("--timed-steps", type=int, default=50_000, help="steps timed (states cycled)")
    args = parser.parse_args()
    trees = {"this": HERE, "other": args.other.resolve()}
    for src in trees.values():  # compile, untimed
        bench(src, min(args.objects), 50, 100)
    print("| objects | rows (this) | rows (other) | this median [us] | other median [us] | this / other |")
    print("|---|---|---|---|---|---|")
    for n in args.objects:
        medians: dict[str, list[float]] = {name: [] for name in trees}
        rows = {}
        for _ in range(args.rounds):
            for name, src in trees.items():
                d = bench(src, n, args.steps, args.timed_steps)
                medians[name].append(d["step_us"]["median"])
                rows[name] = d["rows"]
        this, other = (statistics.median(medians[name]) for name in trees)
        print(
            f"| {n} | {rows['this']} | {rows['other']} | {this:.1f} | {other:.1f} | {this / other:.3f} |",
            flush=True,
        )
