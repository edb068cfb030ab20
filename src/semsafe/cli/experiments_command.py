"""``semsafe experiments NAME|all [-o DIR] [--episodes N] [--seed S] [--json]``."""

from __future__ import annotations

import argparse
import sys

from semsafe.cli.arg_types import positive_int
from semsafe.cli.output_paths import output_folder
from semsafe.cli.report import print_json


def add_experiments_args(p: argparse.ArgumentParser) -> None:
    from semsafe.experiments.report import EXPERIMENTS

    p.add_argument("name", choices=[*EXPERIMENTS, "all"], help="the experiment, or all of them")
    p.add_argument("-o", "--output", default="semsafe_experiments", help="folder for figures and report.md")
    p.add_argument(
        "--episodes", type=positive_int, default=None, help="episodes per setting (default: each one's own)"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    p.add_argument("--json", action="store_true", help="print one JSON document")


def run_experiments(args: argparse.Namespace) -> int:
    from semsafe.cli.progress import Progress
    from semsafe.experiments.report import EXPERIMENTS, run_all, write_report

    names = list(EXPERIMENTS) if args.name == "all" else [args.name]
    out = output_folder(args.output)
    out.mkdir(parents=True, exist_ok=True)
    docs = run_all(names, args.episodes, args.seed, out, Progress(len(names), "experiments", not args.json))
    report = write_report(docs, out)
    if args.json:
        print_json(docs if len(docs) > 1 else docs[names[0]])
    else:
        print(report.read_text())
        print(f"wrote {report}", file=sys.stderr)
    return 0
