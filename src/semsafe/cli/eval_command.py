"""``semsafe eval SCENE.yaml [...]``: the three modes on any scene files."""

from __future__ import annotations

import argparse
import json
import sys
import time

from semsafe.cli.report import as_json, format_perception, format_table
from semsafe.sim.evaluate import evaluate


def perceived_settings(args: argparse.Namespace):
    """The camera sweep, pipeline options and backend of ``--geometry perceived``."""
    from semsafe.pipeline import PipelineOptions
    from semsafe.sim.perceived_map import CameraSweep, PerceivedSettings

    return PerceivedSettings(
        CameraSweep(args.views, args.width, args.height, args.seed),
        PipelineOptions(
            segmenter=args.segmenter, labels=args.labels, clip_checkpoint=args.clip_checkpoint, seed=args.seed
        ),
        args.backend,
    )


def stage_printer(enabled: bool):
    """A progress callback printing ``[stage] message`` with the elapsed time to stderr."""
    t0 = time.perf_counter()

    def show(stage: str, message: str) -> None:
        if enabled:
            print(f"  [{time.perf_counter() - t0:6.1f} s] {stage:8s} {message}", file=sys.stderr, flush=True)

    return show


def run_scenes(args: argparse.Namespace, paths: list, modes: tuple[str, ...]) -> list[dict]:
    """``evaluate`` with the command line's settings (shared by ``eval`` and ``demo``)."""
    perceived = args.geometry == "perceived"
    return evaluate(
        paths,
        args.episodes,
        args.seed,
        args.rate,
        args.duration,
        modes,
        args.workers,
        args.geometry,
        perceived_settings(args) if perceived else None,
        stage_printer(perceived and not args.json),
    )


def run_eval(args: argparse.Namespace) -> int:
    """Evaluate, then print the table or the JSON document."""
    results = run_scenes(args, args.scenes, tuple(args.modes))
    if args.json:
        print(json.dumps(as_json(results, args.geometry), indent=2))
        return 0
    if args.geometry == "perceived":
        print(format_perception(results) + "\n")
    print(format_table(results, group_key="scene"))
    return 0
