"""``semsafe perceive FRAMES --held H -o MAP_DIR``: camera frames to a reviewable safety map."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from semsafe.exceptions import FrameError, InvalidInputError
from semsafe.reasoning.hazard_rules import EMPTY_HANDS
from semsafe.world.scene import HeldObject, parse_held


def add_perceive_args(p: argparse.ArgumentParser) -> None:
    from semsafe.cli.reason_command import add_backend_args
    from semsafe.geometry.primitives import SHAPES
    from semsafe.perception.segmentation import SEGMENTERS
    from semsafe.pipeline import LABELLERS

    p.add_argument("frames", help="frames folder (semsafe, Replica or ScanNet layout)")
    p.add_argument("-o", "--output", required=True, help="safety map folder to write")
    p.add_argument("--held", required=True, help='the held object, e.g. "cup of water" ("nothing")')
    p.add_argument("--held-shape", choices=SHAPES, default=None, help="default: robot.json's, else cylinder")
    p.add_argument(
        "--held-size", type=float, nargs="+", default=None, help="box: x y z; cylinder: r h; sphere: r [m]"
    )
    p.add_argument("--segmenter", choices=SEGMENTERS, default="tabletop")
    p.add_argument("--sam-checkpoint", default=None, help="Segment Anything checkpoint file (sam)")
    p.add_argument("--labels", choices=LABELLERS, default="oracle", help="who names the objects")
    p.add_argument("--names", default=None, help='--labels names: JSON {"object or label": "name"}')
    p.add_argument("--clip-checkpoint", default=None, help="--labels clip: local OpenCLIP weights file")
    p.add_argument("--clip-model", default="ViT-B-32")
    p.add_argument("--stride", type=int, default=1, help="use every N-th frame")
    p.add_argument("--scene", default="", help='scene description for the reasoner, e.g. "home office desk"')
    p.add_argument("--max-parts", type=int, default=4, help="largest number of superquadrics per envelope")
    p.add_argument("--z-top", type=float, default=1.2, help="workspace top [m] (relation regions end there)")
    p.add_argument("--z-bottom", type=float, default=0.0, help="workspace bottom [m] (the table top)")
    add_backend_args(p)


def _held(args: argparse.Namespace, robot_info: dict | None) -> HeldObject | None:
    """The held object of the command line; shape and size default to those the frames'
    ``robot.json`` records, else a 4 cm x 10 cm cylinder."""
    if args.held.strip().lower() in EMPTY_HANDS:
        return None
    stored = (robot_info or {}).get("held") or {}
    shape = args.held_shape or stored.get("shape") or "cylinder"
    size = args.held_size or (stored.get("size") if shape == stored.get("shape") else None) or [0.04, 0.10]
    return parse_held({"name": args.held, "shape": shape, "size": list(size)}, "--held")


def run_perceive(args: argparse.Namespace) -> int:
    """Run the pipeline on the frames and write the safety map (``semsafe.pipeline``)."""
    from semsafe.cli.eval_command import stage_printer
    from semsafe.cli.reason_command import _reasoner
    from semsafe.perception.frame_folder import load_frames, load_robot_info
    from semsafe.pipeline import PipelineOptions, perceive
    from semsafe.robots.fr3 import fr3_spec
    from semsafe.robots.loader import load_robot
    from semsafe.world.relations import RelationParameters

    if args.stride < 1 or args.max_parts < 1:
        raise FrameError(args.frames, "--stride and --max-parts must be positive integers")
    names = {}
    if args.labels == "names":
        if not args.names:
            raise FrameError("--names", "--labels names needs --names names.json")
        try:
            names = json.loads(Path(args.names).read_text())
            if not isinstance(names, dict):
                raise ValueError("not an object")
        except (OSError, ValueError) as exc:
            raise FrameError(args.names, f"--names must be a JSON object of names: {exc}") from exc
    info = load_robot_info(args.frames)
    robot_name = (info or {}).get("robot", "fr3")
    robot = fr3_spec() if robot_name == "fr3" else load_robot(robot_name)
    held = _held(args, info)
    in_frames = parse_held((info or {}).get("held"), "robot.json")
    try:
        workspace = RelationParameters(z_top=args.z_top, z_bottom=args.z_bottom)
    except InvalidInputError as exc:
        raise FrameError("--z-top/--z-bottom", str(exc)) from exc
    options = PipelineOptions(
        segmenter=args.segmenter,
        labels=args.labels,
        names={str(k): str(v) for k, v in names.items()},
        clip_checkpoint=args.clip_checkpoint,
        clip_model=args.clip_model,
        sam_checkpoint=args.sam_checkpoint,
        max_parts=args.max_parts,
        table_z=args.z_bottom,
    )
    frames = load_frames(args.frames, args.stride)
    show = stage_printer(True)
    safety_map = perceive(
        frames,
        held,
        options,
        _reasoner(args),
        args.backend,
        workspace,
        args.scene,
        robot,
        in_frames or held,
        show,
    )
    safety_map.provenance["frames_folder"] = str(args.frames)
    path = safety_map.save(args.output)
    ctx = safety_map.context
    if args.json:
        doc = {
            "map": str(path),
            "objects": [
                {"name": o.name, "label": o.label, "points": o.point_count, "envelopes": len(o.parts)}
                for o in safety_map.objects
            ],
            "context": ctx.to_document(),
            "provenance": safety_map.provenance,
        }
        print(json.dumps(doc, default=str))
        return 0
    for o in safety_map.objects:
        flag = "  (unknown: constrained conservatively)" if o.name in ctx.unknown else ""
        print(
            f"  {o.name:22s} {o.label_source:7s} {o.point_count:7d} points {len(o.parts)} envelope(s){flag}"
        )
    from semsafe.cli.reason_command import _print_context

    _print_context(ctx)
    for name in ctx.unknown:
        print(f"semsafe: warning: unknown object {name!r}: constrained conservatively", file=sys.stderr)
    print(f"wrote {path} and {Path(args.output) / 'safety_map.png'}")
    return 0
