"""The ``semsafe`` command: ``demo``, ``eval``, ``fit``, ``bench``, ``reason``, ``bench-reasoner``,
``render``, ``map`` and ``perceive``.

Every sub-command is reachable through ``main(argv)`` (tests call it directly). User errors
(a malformed scene file, an unknown name) print one line to stderr and exit with code 2.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence

import numpy as np

from semsafe.exceptions import SemsafeError
from semsafe.sim.scene_setup import GEOMETRIES, MODES
from semsafe.world.relations import RELATIONS


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return value


def _duration(text: str) -> float:
    value = float(text)
    if not (np.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text}")
    return value


def _rate(text: str) -> float:
    value = float(text)
    if not 1.0 <= value <= 1000.0:
        raise argparse.ArgumentTypeError(f"rate must lie in [1, 1000] Hz, got {text}")
    return value


def configure_logging(verbose: int, quiet: bool) -> None:
    """semsafe's log (stops, recoveries, LLM retries, degraded results) to stderr: warnings by
    default, info with -v, debug with -vv, errors only with --quiet."""
    level = logging.ERROR if quiet else (logging.WARNING, logging.INFO, logging.DEBUG)[min(verbose, 2)]
    logger = logging.getLogger("semsafe")
    logger.setLevel(level)
    if not any(isinstance(h, _StderrHandler) for h in logger.handlers):
        handler = _StderrHandler()
        handler.setFormatter(logging.Formatter("semsafe: %(levelname)s: %(message)s"))
        logger.addHandler(handler)


class _StderrHandler(logging.StreamHandler):
    """Writes to whatever ``sys.stderr`` is when a record comes (tests capture it per call)."""

    def emit(self, record: logging.LogRecord) -> None:
        self.stream = sys.stderr
        super().emit(record)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every sub-command."""
    parser = argparse.ArgumentParser(prog="semsafe", description="Semantic safety filter for manipulators.")
    loudness = parser.add_mutually_exclusive_group()
    loudness.add_argument(
        "-v", "--verbose", action="count", default=0, help="log more: -v info (LLM retries), -vv debug"
    )
    loudness.add_argument(
        "--quiet", action="store_true", help="log errors only (no stop or recovery warnings)"
    )
    sub = parser.add_subparsers(dest="command", required=True)

    def episodes_args(p: argparse.ArgumentParser, episodes: int, geometry: str) -> None:
        p.add_argument(
            "--episodes",
            type=_positive_int,
            default=episodes,
            help="careless-operator episodes per scene and mode",
        )
        p.add_argument("--seed", type=int, default=0, help="seed of the first episode's operator")
        p.add_argument("--rate", type=_rate, default=45.0, help="filter rate [Hz] (physics runs at 1 kHz)")
        p.add_argument("--duration", type=_duration, default=10.0, help="episode length [s]")
        p.add_argument("--workers", type=_positive_int, default=None, help="processes (default: all cores)")
        p.add_argument("--json", action="store_true", help="print one JSON document")
        p.add_argument(
            "--geometry",
            choices=GEOMETRIES,
            default=geometry,
            help="what the filter sees: scene primitives, superquadrics fitted to simulated clouds, or "
            "the safety map perceived from rendered frames (render, map, reason, fit)",
        )
        perceived_args(p)

    def perceived_args(p: argparse.ArgumentParser) -> None:
        from semsafe.perception.segmentation import SEGMENTERS
        from semsafe.pipeline import LABELLERS
        from semsafe.reasoning.backends import BACKENDS

        g = p.add_argument_group("perceived geometry")
        g.add_argument("--segmenter", choices=SEGMENTERS, default="tabletop")
        g.add_argument(
            "--labels",
            choices=LABELLERS,
            default="oracle",
            help="oracle: the rendered instance masks vote; names: the scene file's names, as a user "
            "would type them (given by the same vote); clip: OpenCLIP; none: every object unnamed",
        )
        g.add_argument("--clip-checkpoint", default=None, help="--labels clip: local OpenCLIP weights file")
        g.add_argument("--reasoner", choices=BACKENDS, default="rules", help="the reasoner's backend")
        g.add_argument("--views", type=_positive_int, default=16, help="rendered camera views per scene")
        g.add_argument("--width", type=_positive_int, default=640, help="rendered image width [px]")
        g.add_argument("--height", type=_positive_int, default=480, help="rendered image height [px]")

    demo = sub.add_parser(
        "demo", help="the paper's Table II: three scenes, their held objects, three filters"
    )
    episodes_args(demo, 5, "perceived")
    demo.add_argument("--out", default="semsafe_out", help="folder for demo.json and demo.png")

    ev = sub.add_parser("eval", help="violation rates of the three modes on scene files")
    ev.add_argument("scenes", nargs="*", help="scene YAML files (or random:SEED)")
    ev.add_argument(
        "--random-scenes",
        type=_positive_int,
        default=0,
        help="add N random tabletop scenes (seeds from --seed)",
    )
    ev.add_argument("--backend", choices=("process", "ray"), default="process", help="where episodes run")
    ev.add_argument("--address", default=None, help="ray: the cluster's address (default: a local one)")
    ev.add_argument("--results", default=None, help="stream every episode to this JSON Lines file")
    ev.add_argument("--resume", action="store_true", help="skip the episodes --results already holds")
    ev.add_argument("--modes", nargs="+", choices=MODES, default=list(MODES), help="filters to run")
    ev.add_argument(
        "--session", default=None, help="score this recorded run (semsafe teleop --record) instead"
    )
    episodes_args(ev, 5, "primitives")

    fit = sub.add_parser(
        "fit", help="superquadric envelopes of a point cloud (.ply .pcd .xyz .txt .npy) or of a map's objects"
    )
    fit.add_argument(
        "points", help="point-cloud file [m], or a safety map or object map folder (every object)"
    )
    fit.add_argument("--relation", choices=RELATIONS, default=None, help="fit this relation's region instead")
    fit.add_argument("--max-parts", type=_positive_int, default=4, help="largest number of superquadrics")
    fit.add_argument("--seed", type=int, default=0)
    fit.add_argument(
        "--viewpoint",
        type=float,
        nargs=3,
        action="append",
        metavar=("X", "Y", "Z"),
        help="a camera position [m] the points were seen from (repeat for several; default: all round)",
    )
    fit.add_argument("--json", action="store_true", help="print one JSON document")

    bench = sub.add_parser("bench", help="filter step timings on a cluttered 17-object scene")
    bench.add_argument("--steps", type=_positive_int, default=2000, help="filter steps to time")
    bench.add_argument("--rate", type=_rate, default=45.0, help="filter rate [Hz]")
    bench.add_argument("--json", action="store_true", help="print one JSON document")

    from semsafe.cli.reason_command import add_backend_args

    reason = sub.add_parser("reason", help="unsafe relations, caution and rotation for a held object")
    reason.add_argument("--held", required=True, help='the held object, e.g. "cup of water" ("nothing")')
    reason.add_argument("--objects", nargs="+", default=None, help="the scene objects")
    reason.add_argument(
        "--map", default=None, help="take the objects from this safety map or object map folder"
    )
    reason.add_argument(
        "--images", nargs="+", default=None, help="openai: name the objects from these images (a VLM)"
    )
    reason.add_argument("--scene", default="", help='scene description, e.g. "home office desk"')
    reason.add_argument("-o", "--output", default=None, help="write the context YAML here")
    add_backend_args(reason)

    bench_reasoner = sub.add_parser("bench-reasoner", help="precision and recall on a constraint dataset")
    bench_reasoner.add_argument("dataset", help="dataset YAML (format of semantic_constraints_dev.yaml)")
    add_backend_args(bench_reasoner)

    from semsafe.cli.perceive_command import add_perceive_args
    from semsafe.cli.perception_commands import add_map_args, add_render_args

    add_perceive_args(
        sub.add_parser("perceive", help="frames -> safety map: map, reason and fit, in one command")
    )

    add_render_args(sub.add_parser("render", help="RGB-D frames of a scene file, rendered by MuJoCo"))
    from semsafe.cli.teleop_command import add_teleop_args

    add_teleop_args(
        sub.add_parser("teleop", help="drive the simulated or a real FR3, certified, live in the browser"),
        False,
    )
    add_teleop_args(
        sub.add_parser("view", help="watch a certified careless-operator run in the browser"), True
    )
    add_map_args(sub.add_parser("map", help="object map (clouds, labels) from RGB-D frames"))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    args = build_parser().parse_args(argv)
    configure_logging(args.verbose, args.quiet)
    try:
        if args.command == "demo":
            from semsafe.cli.demo import run_demo

            return run_demo(args)
        if args.command == "fit":
            from semsafe.cli.fit_command import run_fit

            return run_fit(args)
        if args.command in ("reason", "bench-reasoner"):
            from semsafe.cli.reason_command import run_bench_reasoner, run_reason

            return run_reason(args) if args.command == "reason" else run_bench_reasoner(args)
        if args.command in ("render", "map"):
            from semsafe.cli.perception_commands import run_map, run_render

            return run_render(args) if args.command == "render" else run_map(args)
        if args.command == "perceive":
            from semsafe.cli.perceive_command import run_perceive

            return run_perceive(args)
        if args.command in ("teleop", "view"):
            from semsafe.cli.teleop_command import run_teleop

            return run_teleop(args, watching=args.command == "view")
        if args.command == "eval":
            from semsafe.cli.eval_command import run_eval

            return run_eval(args)
        from semsafe.cli.bench import run_bench

        return run_bench(args)
    except SemsafeError as exc:
        print(f"semsafe: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
