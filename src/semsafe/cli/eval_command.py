"""``semsafe eval SCENE.yaml [...]``: the three modes on any scene files."""

from __future__ import annotations

import argparse
import json

from semsafe.cli.report import as_json, format_table
from semsafe.sim.evaluate import evaluate


def run_eval(args: argparse.Namespace) -> int:
    """Evaluate, then print the table or the JSON document."""
    results = evaluate(
        args.scenes,
        args.episodes,
        args.seed,
        args.rate,
        args.duration,
        tuple(args.modes),
        args.workers,
        args.geometry,
    )
    if args.json:
        print(json.dumps(as_json(results), indent=2))
    else:
        print(format_table(results, group_key="scene"))
    return 0
