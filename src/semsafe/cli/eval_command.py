"""``semsafe eval SCENE.yaml [...]``: the three modes on any scene files."""

from __future__ import annotations

import argparse
import sys
import time

from semsafe.cli.output_paths import output_file
from semsafe.cli.progress import Progress
from semsafe.cli.report import as_json, format_perception, format_table, print_json
from semsafe.exceptions import SceneError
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
        args.reasoner,
    )


def stage_printer(enabled: bool):
    """A progress callback printing ``[stage] message`` with the elapsed time to stderr."""
    t0 = time.perf_counter()

    def show(stage: str, message: str) -> None:
        if enabled:
            print(f"  [{time.perf_counter() - t0:6.1f} s] {stage:8s} {message}", file=sys.stderr, flush=True)

    return show


def run_scenes(
    args: argparse.Namespace,
    paths: list,
    modes: tuple[str, ...],
    runner: dict | None = None,
    failed: list[dict] | None = None,
) -> list[dict]:
    """``evaluate`` with the command line's settings (shared by ``eval`` and ``demo``);
    ``failed``: ``evaluate``'s."""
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
        runner,
        args.map_updates,
        args.camera_rate,
        failed,
    )


def score_session(args: argparse.Namespace) -> int:
    """``eval SCENE --session FILE``: a recorded run's joint states against the scene's ground truth,
    each where the scene's moving objects were at its scene time (an error when it has none)."""
    import numpy as np

    from semsafe.control.runtime.session_log import load_session
    from semsafe.sim.scene_setup import SceneSetup
    from semsafe.world.scene import load_scene

    if len(args.scenes) != 1:
        raise SceneError("eval", "scenes", "--session scores one scene file: name exactly one")
    session = load_session(args.session)
    scene = load_scene(args.scenes[0])
    recorded = str(session.get("scene", ""))
    if recorded and recorded != scene.name:
        raise SceneError(
            "eval",
            "--session",
            f"{args.session} was recorded on scene {recorded!r}, not {scene.name!r}: name {recorded!r}'s "
            "scene file",
        )
    if not recorded:
        print(
            f"semsafe: warning: {args.session} names no scene: scored against {scene.name!r}", file=sys.stderr
        )
    times = session.get("scene_t")
    timed = times is not None and len(times) == len(session["q"]) and bool(np.isfinite(times).all())
    if not timed and any(o.motion.dynamic for o in scene.objects):
        raise SceneError(
            "eval",
            "--session",
            f"{args.session} has no scene times (not recorded on a simulated robot, or by an older "
            f"semsafe), and {scene.name!r} has objects that move: there is nothing to score them at",
        )
    setup = SceneSetup(scene)
    score = setup.ground_truth().score_joint_states(
        setup.kinematics, session["q"], session["dq"], times if timed else None
    )
    if args.json:
        print_json(score)
    else:
        kinds = ", ".join(f"{k} {v}" for k, v in score["per_kind"].items())
        print(f"{score['samples']} samples, {score['violating_steps']} violating ({kinds})")
    return 0


def run_eval(args: argparse.Namespace) -> int:
    """Evaluate, then print the table or the JSON document."""
    if args.session:
        return score_session(args)
    if args.results:
        output_file(args.results, "--results", make_folder=True)
    if args.moving and not args.random_scenes:
        raise SceneError("eval", "--moving", "makes the --random-scenes N moving ones: ask for N")
    kind = "random-moving" if args.moving else "random"
    scenes = list(args.scenes) + [f"{kind}:{args.seed + k}" for k in range(args.random_scenes)]
    if not scenes:
        raise SceneError("eval", "scenes", "name scene files or ask for --random-scenes N")
    runner = {
        "backend": args.executor,
        "address": args.address,
        "results": args.results,
        "resume": args.resume,
    }
    if not args.json:
        runner["progress"] = Progress(1, "episodes")
    failed: list[dict] = []
    results = run_scenes(args, scenes, tuple(args.modes), runner, failed)
    if args.json:
        print_json(as_json(results, args.geometry, failed))
        return 0
    for f in failed:
        print(f"semsafe: {f['scene']}: perception failed, left out: {f['reason']}", file=sys.stderr)
    if args.geometry == "perceived":
        print(format_perception(results) + "\n")
    print(format_table(results, group_key="scene"))
    return 0
