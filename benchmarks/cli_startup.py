"""How long ``semsafe --help`` takes (target: under 0.3 s), and ``semsafe eval --help`` for contrast.

Each command runs ``--runs`` times in a fresh interpreter; printed: median and max wall time.

Run: python benchmarks/cli_startup.py [--runs 7]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time


def wall_times(argv: list[str], runs: int) -> list[float]:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(argv, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return times


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    exe = shutil.which("semsafe") or sys.executable
    base = [exe] if exe.endswith("semsafe") else [exe, "-m", "semsafe.cli.main"]
    for extra in (["--help"], ["eval", "--help"]):
        t = wall_times(base + extra, args.runs)
        print(f"semsafe {' '.join(extra):12s} median {statistics.median(t):.3f} s, max {max(t):.3f} s")


if __name__ == "__main__":
    main()
