"""``semsafe perceive FRAMES --held H -o MAP_DIR``: camera frames to a reviewable safety map."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from semsafe.cli.output_paths import output_folder
from semsafe.cli.report import print_json
from semsafe.exceptions import FrameError, InvalidInputError
from semsafe.reasoning.hazard_rules import EMPTY_HANDS
from semsafe.world.scene import HeldObject, parse_held


def add_perceive_args(p: argparse.ArgumentParser) -> None:
    from semsafe.cli.reason_command import add_backend_args
    from semsafe.cli.source_args import add_source_args
    from semsafe.geometry.shapes.primitives import SHAPES
    from semsafe.perception.segmentation import SEGMENTERS
    from semsafe.pipeline import LABELLERS

    add_source_args(p)
    p.add_argument("-o", "--output", required=True, help="safety map folder to write")
    p.add_argument("--held", required=True, help='the held object, e.g. "cup of water" ("nothing")')
    p.add_argument("--held-shape", choices=SHAPES, default=None, help="default: robot.json's, else cylinder")
    p.add_argument(
        "--held-size", type=float, nargs="+", default=None, help="box: x y z; cylinder: r h; sphere: r [m]"
    )
    p.add_argument("--segmenter", choices=SEGMENTERS, default="tabletop", help="how frames become objects")
    p.add_argument("--sam-checkpoint", default=None, help="Segment Anything checkpoint file (sam)")
    p.add_argument("--labels", choices=LABELLERS, default="oracle", help="who names the objects")
    p.add_argument("--names", default=None, help='--labels names: JSON {"object or label": "name"}')
    p.add_argument("--clip-checkpoint", default=None, help="--labels clip: local OpenCLIP weights file")
    p.add_argument("--clip-model", default="ViT-B-32", help="OpenCLIP architecture of --clip-checkpoint")
    p.add_argument("--scene", default="", help='scene description for the reasoner, e.g. "home office desk"')
    p.add_argument("--max-parts", type=int, default=4, help="largest number of superquadrics per envelope")
    p.add_argument("--z-top", type=float, default=1.2, help="workspace top [m] (relation regions end there)")
    p.add_argument("--z-bottom", type=float, default=0.0, help="workspace bottom [m] (the table top)")
    add_backend_args(p)


def _held(args: argparse.Namespace, in_frames: HeldObject | None) -> HeldObject | None:
    """The held object of the command line; shape and size default to those of the object the
    frames' ``robot.json`` records, else a 4 cm x 10 cm cylinder."""
    if args.held.strip().lower() in EMPTY_HANDS:
        return None
    shape = args.held_shape or (in_frames.shape if in_frames else "cylinder")
    stored = list(in_frames.size) if in_frames and in_frames.shape == shape else None
    size = args.held_size or stored or [0.04, 0.10]
    return parse_held({"name": args.held, "shape": shape, "size": list(size)}, "--held")


def run_perceive(args: argparse.Namespace) -> int:
    """Run the pipeline on the frames and write the safety map (``semsafe.pipeline``)."""
    from semsafe.cli.eval_command import stage_printer
    from semsafe.cli.perception_commands import read_names
    from semsafe.cli.reason_command import _reasoner
    from semsafe.cli.source_args import open_frames, source_warnings
    from semsafe.pipeline import PipelineOptions, perceive
    from semsafe.viz.safety_map_view import save_safety_map_picture
    from semsafe.world.relations import RelationParameters
    from semsafe.world.safety_map import PICTURE_FILE

    output_folder(args.output)
    if args.max_parts < 1:
        raise FrameError(args.frames, "--max-parts must be a positive integer")
    if args.labels == "names" and not args.names:
        raise FrameError("--names", "--labels names needs --names names.json")
    names = read_names(args.names) if args.labels == "names" else {}
    source, robot, in_frames = open_frames(args)
    held = _held(args, in_frames)
    try:
        workspace = RelationParameters(z_top=args.z_top, z_bottom=args.z_bottom)
    except InvalidInputError as exc:
        raise FrameError("--z-top/--z-bottom", str(exc)) from exc
    options = PipelineOptions(
        segmenter=args.segmenter,
        labels=args.labels,
        names=names,
        clip_checkpoint=args.clip_checkpoint,
        clip_model=args.clip_model,
        sam_checkpoint=args.sam_checkpoint,
        max_parts=args.max_parts,
        table_z=args.z_bottom,
    )
    show = stage_printer(True)
    show("frames", source.description)
    safety_map = perceive(
        source,
        held,
        options,
        _reasoner(args),
        args.reasoner,
        workspace,
        args.scene,
        robot,
        in_frames or held,
        show,
    )
    safety_map.provenance["frames_folder"] = str(args.frames)
    safety_map.provenance["frame_source"] = source.description
    for warning in source_warnings(source):
        print(f"semsafe: warning: {warning}", file=sys.stderr)
    path = safety_map.save(args.output)
    save_safety_map_picture(safety_map, Path(args.output) / PICTURE_FILE)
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
        print_json(doc)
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
    print(f"wrote {path} and {Path(args.output) / PICTURE_FILE}")
    return 0
