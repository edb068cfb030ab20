"""``semsafe teleop`` and ``semsafe view``: a certified run on a simulated or a real FR3, live in the browser.

``teleop SCENE.yaml|MAP_DIR --robot sim|franky [--ip HOST] --input browser|spacemouse|gamepad|careless``
runs the certified loop (``control.runtime.certified_loop``) with that command source, at ``--rate``,
through the filter of ``--mode`` (built from the safety map alone: the scene's, or the folder's).
``view`` is the same run watched, not driven: the careless operator moves the arm. With the
browser input (or ``--view``), the live view (``viz.live_view``) is served and its URL printed.
``--record FILE.npz`` saves the session; ``--json`` prints the run's figures, with violations
judged against the scene's ground truth on the joint states read back from the robot (null for
a safety map folder, which has no ground truth), where a moving scene's objects were then.

``--map-updates live`` (a scene file on the simulated arm): the objects move as the scene file
says, and a perception thread (``control.runtime.live_map_feed``) sends the filters the scene's
truth every 1 / ``--camera-rate`` s (perfect perception; ``sim.map_updates.TruthUpdates``); the
view redraws each map. The figures gain ``map_updates: {count, latency_ms}``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from semsafe.cli.output_paths import output_file
from semsafe.cli.report import print_json
from semsafe.exceptions import InvalidInputError

INPUTS = ("browser", "spacemouse", "gamepad", "careless")
ROBOTS = ("sim", "franky")


def add_teleop_args(p: argparse.ArgumentParser, watching: bool) -> None:
    """The arguments of ``teleop`` (``watching``: of ``view``)."""
    from semsafe.cli.arg_types import duration, rate
    from semsafe.sim.map_updates import MAP_UPDATES
    from semsafe.sim.scene_setup import MODES

    p.add_argument("target", help="a scene YAML file, or a safety map folder (semsafe perceive)")
    p.add_argument("--robot", choices=ROBOTS, default="sim", help="the simulated arm, or an FR3 via franky")
    p.add_argument("--ip", default="127.0.0.1", help="--robot franky: the robot's (or franky-sim's) address")
    if not watching:
        p.add_argument("--input", choices=INPUTS, default="browser", help="the command source")
        p.add_argument(
            "--view",
            action="store_true",
            help="serve the live view (its URL printed) with any --input too; --input browser always "
            "serves it",
        )
    mode_help = "the filter" if watching else "the filter (the first one: the browser page can switch it)"
    p.add_argument("--mode", choices=MODES, default="semantic", help=mode_help)
    p.add_argument("--rate", type=rate, default=45.0, help="control loop rate [Hz]")
    p.add_argument(
        "--duration", type=duration, default=None, help="stop after this long [s] (default: Ctrl+C)"
    )
    p.add_argument("--seed", type=int, default=0, help="the careless operator's seed")
    p.add_argument(
        "--map-updates",
        choices=MAP_UPDATES,
        default="once",
        help="the map of t = 0, or a live map (a scene file, --robot sim)",
    )
    p.add_argument("--camera-rate", type=rate, default=10.0, help="--map-updates live: maps per second [Hz]")
    p.add_argument("--record", default=None, help="save the session (q, commands, h) to this .npz file")
    p.add_argument("--json", action="store_true", help="print the run's figures as one JSON document")
    p.add_argument("--host", default="127.0.0.1", help="the live view's address")
    p.add_argument("--port", type=int, default=8080, help="the live view's port")


def _setup(target: str):
    """(scene, safety map, true scene) of a scene file (its own map, itself) or a safety map
    folder (a scene of the arm and held object alone, the map, None)."""
    from semsafe.world.safety_map import load_safety_map
    from semsafe.world.scene import Scene, SemanticSpec, load_scene

    if Path(target).is_dir():
        safety_map = load_safety_map(target)
        empty = Scene(Path(target).name, (), safety_map.held, SemanticSpec(), workspace=safety_map.workspace)
        return empty, safety_map, None
    scene = load_scene(target)
    return scene, None, scene


def _source(name: str, scene, view, seed: int):
    """The command source (t, state) -> twist of ``--input``."""
    from semsafe.sim.operators import careless_operator
    from semsafe.viz.twist_shaping import TwistShaper

    if name == "browser":
        return view.source
    if name == "careless":
        op = careless_operator(scene, seed)
        return lambda t, state: op(t, state.p_tcp, state.R_tcp)
    from semsafe.viz.input_devices import GamepadInput, SpaceMouseInput

    device = SpaceMouseInput() if name == "spacemouse" else GamepadInput()
    shaper = TwistShaper()
    return lambda t, state: shaper.shape(t, device.twist())


def run_teleop(args: argparse.Namespace, watching: bool = False) -> int:
    """Run ``teleop`` (or ``view``); exit code 0."""
    import numpy as np

    from semsafe.control.certifier.map_filter import FilterSettings
    from semsafe.control.runtime.certified_loop import WATCHDOG_PERIODS, CertifiedLoop
    from semsafe.control.runtime.live_map_feed import LiveMapFeed
    from semsafe.control.runtime.session_log import SessionLog
    from semsafe.sim.evaluate import latency_ms
    from semsafe.sim.map_updates import TruthUpdates
    from semsafe.sim.scene_setup import MODES, SceneSetup

    if args.record:
        output_file(args.record, "--record", ".npz")
    source_name = "careless" if watching else args.input
    live = args.map_updates == "live"
    if live and (Path(args.target).is_dir() or args.robot != "sim"):
        raise InvalidInputError("--map-updates live needs a scene file and --robot sim (its truth moves)")
    scene, safety_map, truth_scene = _setup(args.target)
    timeout = WATCHDOG_PERIODS / args.rate  # the filter's guarantee covers what the watchdog allows
    settings = FilterSettings(max_period=timeout, map_period=1.0 / args.camera_rate)
    setup = SceneSetup(scene, settings, safety_map=safety_map)
    if live:  # every map rebuilds each filter's rows: only those of modes the run can pick
        switchable = not watching and (source_name == "browser" or args.view)
        picked = MODES if switchable else {args.mode, "semantic"}
        filters = {
            m: setup.make_live_filter(m, args.rate, clock=lambda: robot.scene_time()) if m in picked else None
            for m in MODES
        }
    else:
        filters = {mode: setup.make_filter(mode, args.rate) for mode in MODES}
    robot = _robot(args, setup, timeout)
    view = feed = None
    try:
        if watching or source_name == "browser" or getattr(args, "view", False):
            from semsafe.viz.live_view import LiveView

            view = LiveView(
                setup.safety_map,
                setup.kinematics,
                setup.held_indices,
                filters["semantic"],
                truth_scene,
                args.host,
                args.port,
                modes=MODES if not watching else (),
                mode=args.mode,
                on_mode=lambda m: setattr(loop, "filt", filters[m]),
            )
            print(f"semsafe: live view at {view.url}", file=sys.stderr, flush=True)
        if live:
            truth = TruthUpdates(scene, 1.0 / args.camera_rate)
            feed = LiveMapFeed(
                lambda t: truth.capture(None, t)[0],
                [f for f in filters.values() if f is not None],
                robot.scene_time,
                truth.period,
                view.show_map if view is not None else None,
            )
        source = _source(source_name, scene, view, args.seed)
        scene_clock = getattr(robot, "scene_time", None)
        log = SessionLog(filters["semantic"].barrier_names, args.rate, args.mode, scene.name, scene_clock)
        steps = [log.add] + ([view.on_step] if view is not None else [])
        if args.duration is None and not args.json:
            steps.append(
                _announce_once(
                    f"semsafe: {'view' if watching else 'teleop'} running at {args.rate:g} Hz; Ctrl+C stops"
                )
            )
        loop = CertifiedLoop(
            robot,
            setup.kinematics,
            filters[args.mode],
            source,
            args.rate,
            timeout,
            on_step=lambda step: [f(step) for f in steps],
        )
        report = loop.run(args.duration or 1e9)
    finally:
        if feed is not None:
            feed.close()
        robot.close()
        if view is not None:
            view.close()
    if args.record:
        log.save(args.record)
    summary = report.summary()
    score = None
    if truth_scene is not None:
        states = log.arrays()
        times = states["scene_t"] if np.isfinite(states["scene_t"]).all() else None
        score = setup.ground_truth().score_joint_states(setup.kinematics, states["q"], states["dq"], times)
    summary["violating_steps"] = None if score is None else score["violating_steps"]
    summary["per_kind"] = None if score is None else score["per_kind"]
    if feed is not None:
        summary["map_updates"] = {"count": len(feed.latencies), "latency_ms": latency_ms(feed.latencies)}
    if view is not None:
        summary["view_updates_hz"] = round(view.frames / max(report.duration, 1e-9), 2)
        summary["view_maps_shown"] = view.maps_shown
    summary["interrupted"] = report.interrupted
    if args.json:
        print_json(summary)
    else:
        print(format_summary(summary, args.record))
    return 0


def format_summary(summary: dict, record: str | None) -> str:
    """The run's figures in one line (a safety map folder has no ground truth to score against)."""
    violations = (
        "no ground truth to score against (a safety map folder)"
        if summary["violating_steps"] is None
        else f"violating steps {summary['violating_steps']}"
    )
    stopped = "stopped by Ctrl+C after " if summary["interrupted"] else ""
    recorded = f"; recorded to {record}" if record else ""
    kinds = ", ".join(f"{kind} {n}" for kind, n in summary["watchdog_stops_by_kind"].items())
    return (
        f"{stopped}{summary['steps']} steps at {summary['rate_hz']} Hz, watchdog stops "
        f"{summary['watchdog_stops']}{f' ({kinds})' if kinds else ''}, {violations}{recorded}"
    )


def _announce_once(line: str):
    """An ``on_step`` callback printing ``line`` to stderr at the first step (the loop runs)."""
    said = []

    def announce(step) -> None:
        if not said:
            said.append(True)
            print(line, file=sys.stderr, flush=True)

    return announce


def _robot(args: argparse.Namespace, setup, hold: float):
    """The arm of ``--robot``, at the scene's start configuration; it holds each command for
    ``hold`` [s] (the watchdog's timeout, what the certificate covers), so an arm whose loop
    process dies or starves brakes when the watchdog would have."""
    if args.robot == "franky":
        from semsafe.robots.franky_robot import FrankyRobot

        robot = FrankyRobot(args.ip, hold=hold)
        robot.move_to(setup.start_q)
        return robot
    from semsafe.sim.sim_robot import SimRobot

    return SimRobot(setup, hold=hold)


def run_view(args: argparse.Namespace) -> int:
    """Run ``view``: ``teleop`` watched, the careless operator driving."""
    return run_teleop(args, watching=True)
