"""Filter-step timings on the cluttered 17-object scene (the same as ``semsafe bench``).

Run: python benchmarks/filter_step.py [--steps N] [--rate HZ] [--json]
"""

from __future__ import annotations

import sys

from semsafe.cli.main import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
