"""``semsafe render`` (RGB-D frames of a scene file) and ``semsafe map`` (frames -> object map)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from semsafe.cli.output_paths import output_file, output_folder
from semsafe.cli.progress import Progress
from semsafe.cli.report import print_json
from semsafe.exceptions import FrameError


def add_render_args(p: argparse.ArgumentParser) -> None:
    from semsafe.perception.bag_writer import STORAGES

    p.add_argument("scene", help="scene YAML file")
    p.add_argument(
        "-o",
        "--output",
        required=True,
        help="frames to write: a folder, a rosbag2 folder (mcap, sqlite3) or a .bag",
    )
    p.add_argument(
        "--format",
        choices=("folder", *STORAGES, "tum"),
        default="folder",
        help="folder: semsafe's layout; mcap/sqlite3: a ROS 2 bag; ros1: a ROS 1 .bag; tum: TUM RGB-D",
    )
    p.add_argument("--views", type=int, default=60, help="camera poses of the sweep")
    p.add_argument(
        "--wrist",
        choices=("desk", "board"),
        default=None,
        help="a camera on the robot's wrist instead of a hand-held one: views across the desk, or of a "
        "ChArUco board on the table (for semsafe calibrate)",
    )
    p.add_argument("--width", type=int, default=640, help="image width [px]")
    p.add_argument("--height", type=int, default=480, help="image height [px]")
    p.add_argument("--seed", type=int, default=0, help="seed of the camera poses and the depth noise")
    p.add_argument("--no-noise", action="store_true", help="exact depth (still quantised to 1 mm)")
    p.add_argument("--sigma0", type=float, default=0.0012, help="depth noise at z0 = 0.4 m [m]")
    p.add_argument("--sigma-k", type=float, default=0.0019, help="quadratic growth of the noise [m/m^2]")
    p.add_argument("--edge-dropout", type=float, default=0.5, help="fraction of depth-edge pixels missing")
    from semsafe.cli.calibrate_command import add_board_args

    add_board_args(p)
    p.add_argument(
        "--hide-robot",
        action="store_true",
        help="leave the arm and the held object out of the frames (default: visible, as on a real robot)",
    )


def add_map_args(p: argparse.ArgumentParser) -> None:
    from semsafe.cli.source_args import add_source_args
    from semsafe.perception.segmentation import SEGMENTERS

    add_source_args(p)
    p.add_argument("-o", "--output", required=True, help="map to write: a folder, or a file ending in .npz")
    p.add_argument("--segmenter", choices=SEGMENTERS, default="tabletop", help="how frames become objects")
    p.add_argument("--sam-checkpoint", default=None, help="Segment Anything checkpoint file (sam)")
    p.add_argument("--names", default=None, help='JSON {"object or label": "name"} to rename objects')
    p.add_argument(
        "--clip-checkpoint",
        default=None,
        help="label objects with this local OpenCLIP weights file against the ScanNet200 categories",
    )
    p.add_argument("--clip-model", default="ViT-B-32", help="OpenCLIP architecture of --clip-checkpoint")
    p.add_argument(
        "--labels",
        choices=("oracle", "none"),
        default="oracle",
        help="oracle: name every detection by the rendered instance masks (as perceive does); "
        "none: all unnamed (object_1, ...)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON document")


def run_render(args: argparse.Namespace) -> int:
    from semsafe.perception.bag_writer import STORAGES, write_bag
    from semsafe.perception.frame_folder import save_frames
    from semsafe.perception.tum_rgbd import write_tum
    from semsafe.robots.loader import resolve_robot
    from semsafe.sim.camera import DepthNoise, render_scene
    from semsafe.world.scene import load_scene

    if args.format in STORAGES and Path(args.output).exists():
        raise FrameError(args.output, "exists already: a bag is written to a new path")
    if args.format in ("mcap", "sqlite3") and Path(args.output).suffix == ".bag":
        raise FrameError(args.output, "a ROS 2 bag is a folder: name it without .bag (that is ROS 1's file)")
    if args.format == "ros1":
        output_file(args.output, "-o", ".bag", make_folder=True)
    else:
        output_folder(args.output)
    if args.views < 1 or args.width < 16 or args.height < 16:
        raise FrameError(args.output, "--views must be >= 1 and images at least 16x16")
    noise = DepthNoise(
        enabled=not args.no_noise, sigma_0=args.sigma0, k=args.sigma_k, edge_dropout=args.edge_dropout
    )
    scene = load_scene(args.scene)
    if args.wrist is not None:
        from semsafe.cli.calibrate_command import board_from
        from semsafe.sim.wrist_sweep import render_wrist_sweep

        board = board_from(args) if args.wrist == "board" else None
        frames = render_wrist_sweep(
            scene, args.wrist, args.views, args.width, args.height, noise, args.seed, board
        )
    else:
        frames = render_scene(
            scene,
            args.views,
            args.width,
            args.height,
            noise,
            args.seed,
            not args.hide_robot,
            Progress(args.views, "frames rendered"),
        )
    robot = None
    if not args.hide_robot:
        held = scene.held
        robot = {
            "robot": scene.robot,
            "held": None
            if held is None
            else {"name": held.name, "shape": held.shape, "size": list(held.size)},
        }
    if args.format == "folder":
        save_frames(args.output, frames, robot=robot)
    elif args.format == "tum":
        write_tum(args.output, frames, robot)
    else:
        names = list(resolve_robot(scene.robot).joints) if frames and frames[0].q_robot is not None else None
        if names is not None and len(names) != len(frames[0].q_robot):
            names = None
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        write_bag(args.output, frames, args.format, robot, names)
    print(f"wrote {len(frames)} frames ({args.width}x{args.height}) to {args.output} ({args.format})")
    return 0


def read_names(path: str) -> dict[str, str]:
    """The ``--names`` JSON file: {"map name or label": "name"}."""
    try:
        names = json.loads(Path(path).read_text())
        if not isinstance(names, dict):
            raise ValueError("not an object")
    except (OSError, ValueError) as exc:
        raise FrameError(path, f"--names must be a JSON object of names: {exc}") from exc
    return {str(k): str(v) for k, v in names.items()}


def run_map(args: argparse.Namespace) -> int:
    """Frames -> object map (``pipeline.map_objects``: the robot's pixels removed, segmented,
    fused, labelled, uniquely named)."""
    from semsafe.cli.source_args import open_frames, source_warnings
    from semsafe.pipeline import PipelineOptions, map_objects
    from semsafe.viz.object_map_view import save_object_map_picture

    if Path(args.output).suffix == ".npz":
        output_file(args.output, "-o", make_folder=True)
    else:
        output_folder(args.output)
    names = read_names(args.names) if args.names else {}
    labels = "clip" if args.clip_checkpoint else "names" if args.names else args.labels
    options = PipelineOptions(
        segmenter=args.segmenter,
        labels=labels,
        names=names,
        clip_checkpoint=args.clip_checkpoint,
        clip_model=args.clip_model,
        sam_checkpoint=args.sam_checkpoint,
    )
    source, robot, held_in_frames = open_frames(args)
    on_frame = Progress(getattr(source, "expected_frames", None) or 0, "frames mapped", enabled=not args.json)
    object_map, provenance = map_objects(source, options, robot, held_in_frames, on_frame=on_frame)
    for warning in provenance["warnings"] + source_warnings(source):
        print(f"semsafe: warning: {warning}", file=sys.stderr)
    fps = provenance["frames_per_second"]
    out = Path(args.output)
    object_map.save(out)
    picture = out.with_suffix(".png") if out.suffix == ".npz" else out / "top_view.png"
    save_object_map_picture(object_map, picture)
    doc = {"objects": object_map.summary(), "frames": object_map.frames, "fps": fps}
    if args.json:
        print_json(doc)
        return 0
    for o in doc["objects"]:
        c, e = o["centroid"], o["extent"]
        print(
            f"  {o['name']:20s} {o['label']:16s} {o['points']:7d} points  centre "
            f"({c[0]:.3f}, {c[1]:.3f}, {c[2]:.3f}) m  extent ({e[0]:.3f}, {e[1]:.3f}, {e[2]:.3f}) m"
        )
    n = len(doc["objects"])
    print(f"{n} objects from {doc['frames']} frames at {fps:.1f} frames/s; wrote {out}, {picture}")
    return 0
