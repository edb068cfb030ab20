"""The ``semsafe`` command: one sub-command per job, each an argument adder and a run function.

Every sub-command is reachable through ``main(argv)`` (tests call it directly). The parser is
built lazily: ``semsafe --help`` lists the sub-commands without importing any of them, and only
the chosen one's arguments (and modules) are loaded. User errors (a malformed scene file, an
unknown name) print one line to stderr and exit with code 2; Ctrl+C prints one line and exits with
code 130 (``teleop`` and ``view``, whose normal stop it is, end their run and exit 0). Help shows
every default.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import sys
from collections.abc import Callable, Sequence

from semsafe.cli.arg_types import duration, positive_int, rate, renamed
from semsafe.cli.interrupt import INTERRUPTED, InterruptHandler
from semsafe.exceptions import SemsafeError, interrupted_by_ctrl_c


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


# ---------------------------------------------------------------------- argument adders
def _episode_args(p: argparse.ArgumentParser, episodes: int, geometry: str) -> None:
    from semsafe.sim.map_updates import MAP_UPDATES
    from semsafe.sim.scene_setup import GEOMETRIES

    p.add_argument("--episodes", type=positive_int, default=episodes, help="episodes per scene and mode")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode's operator")
    p.add_argument("--rate", type=rate, default=45.0, help="filter rate [Hz] (physics runs at 1 kHz)")
    p.add_argument("--duration", type=duration, default=10.0, help="episode length [s]")
    p.add_argument(
        "--map-updates",
        choices=MAP_UPDATES,
        default="once",
        help="the filters' map: once from t = 0, or live during the episode (perceived geometry: "
        "fixed cameras and the tracker; otherwise the scene's truth)",
    )
    p.add_argument(
        "--camera-rate", type=rate, default=10.0, help="--map-updates live: map updates per second [Hz]"
    )
    p.add_argument("--workers", type=positive_int, default=None, help="processes (default: all cores)")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument(
        "--geometry",
        choices=GEOMETRIES,
        default=geometry,
        help="what the filter sees: scene primitives, superquadrics fitted to simulated clouds, or "
        "the safety map perceived from rendered frames (render, map, reason, fit)",
    )
    from semsafe.perception.segmentation import SEGMENTERS
    from semsafe.pipeline import LABELLERS
    from semsafe.reasoning.backends import BACKENDS

    g = p.add_argument_group("perceived geometry")
    g.add_argument("--segmenter", choices=SEGMENTERS, default="tabletop", help="how frames become objects")
    g.add_argument(
        "--labels",
        choices=LABELLERS,
        default="oracle",
        help="oracle: the rendered instance masks vote; names: the scene file's names, as a user "
        "would type them (given by the same vote); clip: OpenCLIP; none: every object unnamed",
    )
    g.add_argument("--clip-checkpoint", default=None, help="--labels clip: local OpenCLIP weights file")
    g.add_argument("--reasoner", choices=BACKENDS, default="rules", help="the reasoner's backend")
    g.add_argument("--views", type=positive_int, default=16, help="rendered camera views per scene")
    g.add_argument("--width", type=positive_int, default=640, help="rendered image width [px]")
    g.add_argument("--height", type=positive_int, default=480, help="rendered image height [px]")


def _add_demo(p: argparse.ArgumentParser) -> None:
    _episode_args(p, 5, "perceived")
    p.add_argument("-o", "--output", default="semsafe_out", help="folder for demo.json, demo.png and maps")


def _add_eval(p: argparse.ArgumentParser) -> None:
    from semsafe.sim.scene_setup import MODES

    p.add_argument("scenes", nargs="*", help="scene YAML files (or random:SEED, random-moving:SEED)")
    p.add_argument(
        "--random-scenes", type=positive_int, default=0, help="add N random scenes (seeds from --seed)"
    )
    p.add_argument(
        "--moving",
        action="store_true",
        help="--random-scenes are moving ones: objects slide, appear, a hand reaches in (random-moving:SEED)",
    )
    p.add_argument("--executor", choices=("process", "ray"), default="process", help="where episodes run")
    p.add_argument("--backend", action=renamed("--executor", "where episodes run"), help=argparse.SUPPRESS)
    p.add_argument("--address", default=None, help="ray: the cluster's address (default: a local one)")
    p.add_argument("--results", default=None, help="stream every episode to this JSON Lines file")
    p.add_argument("--resume", action="store_true", help="skip the episodes --results already holds")
    p.add_argument("--modes", nargs="+", choices=MODES, default=list(MODES), help="filters to run")
    p.add_argument(
        "--session", default=None, help="score this recorded run (semsafe teleop --record) instead"
    )
    _episode_args(p, 5, "primitives")


def _add_fit(p: argparse.ArgumentParser) -> None:
    from semsafe.world.relations import RELATIONS

    p.add_argument("points", help="point-cloud file [m], or a safety map or object map folder (every object)")
    p.add_argument("--relation", choices=RELATIONS, default=None, help="fit this relation's region instead")
    p.add_argument("--max-parts", type=positive_int, default=4, help="largest number of superquadrics")
    p.add_argument("--seed", type=int, default=0, help="seed of the fit's random starts and subsample")
    p.add_argument(
        "--restarts",
        type=positive_int,
        default=1,
        help="fit each union from this many seeds (from --seed) and keep the one the cloud lies nearest "
        "(that many times the time)",
    )
    p.add_argument(
        "--fit-points",
        type=positive_int,
        default=2000,
        help="points of each cloud the union is fitted to (a seeded subsample; the envelopes then "
        "hold every dense point of the whole cloud)",
    )
    p.add_argument(
        "--workers",
        type=positive_int,
        default=os.cpu_count() or 1,
        help="processes that fit a map's objects (default: one per core)",
    )
    p.add_argument(
        "--support-z",
        type=float,
        default=None,
        help="height [m] of the surface the objects rest on: a cloud ending just above it gets its "
        "unseen foot filled in, and its envelope reaches it (default: no support)",
    )
    p.add_argument(
        "--viewpoint",
        type=float,
        nargs=3,
        action="append",
        metavar=("X", "Y", "Z"),
        help="a camera position [m] the points were seen from (repeat for several): the envelope then "
        "holds the space behind the points that no camera saw (default: seen from all round, with a "
        "warning)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON document")


def _add_bench(p: argparse.ArgumentParser) -> None:
    which = p.add_mutually_exclusive_group()
    which.add_argument("--scene", default=None, help="time this scene file (default: the 17-object desk)")
    which.add_argument(
        "--objects", type=positive_int, default=None,
        help="time a seeded random tabletop of N objects, a cup held, above + caution on each",
    )  # fmt: skip
    p.add_argument("--seed", type=int, default=0, help="seed of the --objects scene")
    p.add_argument("--steps", type=positive_int, default=2000, help="closed-loop states to record and time")
    p.add_argument(
        "--timed-steps", type=positive_int, default=None,
        help="time the whole step this many times, cycling over the states (e.g. 100000 for a max)",
    )  # fmt: skip
    p.add_argument("--rate", type=rate, default=45.0, help="filter rate [Hz]")
    p.add_argument("--json", action="store_true", help="print one JSON document")


def _add_reason(p: argparse.ArgumentParser) -> None:
    from semsafe.cli.reason_command import add_backend_args

    p.add_argument("--held", required=True, help='the held object, e.g. "cup of water" ("nothing")')
    p.add_argument("--objects", nargs="+", default=None, help="the scene objects")
    p.add_argument("--map", default=None, help="take the objects from this safety map or object map folder")
    p.add_argument(
        "--images", nargs="+", default=None, help="openai: name the objects from these images (a VLM)"
    )
    p.add_argument("--scene", default="", help='scene description, e.g. "home office desk"')
    p.add_argument("-o", "--output", default=None, help="write the context YAML here")
    add_backend_args(p)


def _add_bench_reasoner(p: argparse.ArgumentParser) -> None:
    from semsafe.cli.reason_command import add_backend_args

    p.add_argument("dataset", help="dataset YAML (format of semantic_constraints_dev.yaml)")
    add_backend_args(p)


def _adder(module: str, name: str, *args) -> Callable[[argparse.ArgumentParser], None]:
    return lambda p: getattr(importlib.import_module(module), name)(p, *args)


COMMANDS: dict[str, tuple[str, Callable[[argparse.ArgumentParser], None], str, str]] = {
    # name: (help, argument adder, module, run function)
    "demo": ("the paper's Table II: three scenes, their held objects, three filters", _add_demo,
             "semsafe.cli.demo", "run_demo"),
    "eval": ("violation rates of the three modes on scene files", _add_eval,
             "semsafe.cli.eval_command", "run_eval"),
    "fit": ("superquadric envelopes of a point cloud (.ply .pcd .xyz .txt .npy) or of a map's objects",
            _add_fit, "semsafe.cli.fit_command", "run_fit"),
    "bench": ("filter step timings on a scene (the 17-object desk by default)", _add_bench,
              "semsafe.cli.bench", "run_bench"),
    "reason": ("unsafe relations, caution and rotation for a held object", _add_reason,
               "semsafe.cli.reason_command", "run_reason"),
    "bench-reasoner": ("precision and recall on a constraint dataset", _add_bench_reasoner,
                       "semsafe.cli.reason_command", "run_bench_reasoner"),
    "perceive": ("frames -> safety map: map, reason and fit, in one command",
                 _adder("semsafe.cli.perceive_command", "add_perceive_args"),
                 "semsafe.cli.perceive_command", "run_perceive"),
    "render": ("RGB-D frames of a scene file, rendered by MuJoCo",
               _adder("semsafe.cli.perception_commands", "add_render_args"),
               "semsafe.cli.perception_commands", "run_render"),
    "calibrate": ("a wrist camera's hand-eye transform from views of a ChArUco board",
                  _adder("semsafe.cli.calibrate_command", "add_calibrate_args"),
                  "semsafe.cli.calibrate_command", "run_calibrate"),
    "map": ("object map (clouds, labels) from RGB-D frames",
            _adder("semsafe.cli.perception_commands", "add_map_args"),
            "semsafe.cli.perception_commands", "run_map"),
    "teleop": ("drive the simulated or a real FR3, certified, live in the browser",
               _adder("semsafe.cli.teleop_command", "add_teleop_args", False),
               "semsafe.cli.teleop_command", "run_teleop"),
    "experiments": ("the paper's other experiments: caution, rotation, clutter, kitchen, data collection",
                    _adder("semsafe.cli.experiments_command", "add_experiments_args"),
                    "semsafe.cli.experiments_command", "run_experiments"),
    "view": ("watch a certified careless-operator run in the browser",
             _adder("semsafe.cli.teleop_command", "add_teleop_args", True),
             "semsafe.cli.teleop_command", "run_view"),
}  # fmt: skip


COMPILING = ("demo", "eval", "fit", "bench", "perceive", "teleop", "experiments", "view")
"""Commands that fit or filter: their first run after an install or an edit compiles every
kernel up front (``kernel_warmup``)."""


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("semsafe")
    except PackageNotFoundError:
        return "unknown"


class _DefaultsFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Help with each default once: none added where the help names its own ("default: all
    cores"), or where there is none (None)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if "(default" in (action.help or "") or action.default is None:
            return action.help
        return super()._get_help_string(action)


class _Parser(argparse.ArgumentParser):
    """A parser whose usage errors are one line, naming the help to read, exit code 2."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; only ``command``'s arguments are added (its modules imported)."""
    formatter = _DefaultsFormatter
    parser = _Parser(
        prog="semsafe", description="Semantic safety filter for manipulators.", formatter_class=formatter
    )
    parser.add_argument("--version", action="version", version=f"semsafe {_version()}")
    loudness = parser.add_mutually_exclusive_group()
    loudness.add_argument(
        "-v", "--verbose", action="count", default=0, help="log more: -v info (LLM retries), -vv debug"
    )
    loudness.add_argument(
        "--quiet", action="store_true", help="log errors only (no stop or recovery warnings)"
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)
    for name, (text, adder, _, _) in COMMANDS.items():
        p = sub.add_parser(name, help=text, description=text, formatter_class=formatter)
        if name == command:
            adder(p)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    # Offscreen rendering needs MuJoCo's GL backend chosen before mujoco is imported: EGL works
    # headless. Set for this process only (importing semsafe sets nothing); the user's value wins.
    os.environ.setdefault("MUJOCO_GL", "egl")
    command = next((a for a in argv if not a.startswith("-")), None)
    args = build_parser(command if command in COMMANDS else None).parse_args(argv)
    configure_logging(args.verbose, args.quiet)
    _, _, module, function = COMMANDS[args.command]
    with InterruptHandler(args.command, hard_stop=args.command not in ("teleop", "view")) as interrupt:
        try:
            if args.command in COMPILING:
                from semsafe.cli.kernel_warmup import ensure_compiled

                ensure_compiled(quiet=args.quiet or getattr(args, "json", False))
            return getattr(importlib.import_module(module), function)(args)
        except SemsafeError as exc:
            print(f"semsafe: error: {exc}", file=sys.stderr)
            return 2
        except (KeyboardInterrupt, SystemError) as exc:  # Ctrl+C: one line (cli.interrupt)
            if not interrupted_by_ctrl_c(exc):
                raise
            interrupt.say()
            return INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
