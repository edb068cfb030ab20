"""``semsafe calibrate FRAMES -o hand_eye.json``: the wrist camera's hand-eye transform from
views of a ChArUco board (``perception.hand_eye``), the TCP pose of each view from its joints."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from semsafe.cli.output_paths import output_file
from semsafe.cli.report import print_json
from semsafe.exceptions import FrameError


def add_board_args(p: argparse.ArgumentParser) -> None:
    """The ChArUco board's options (``render --wrist board`` and ``calibrate``)."""
    g = p.add_argument_group("ChArUco board")
    g.add_argument("--board-squares", default="7x5", help="squares across x down, e.g. 7x5")
    g.add_argument("--board-square", type=float, default=0.04, help="side of a square [m]")
    g.add_argument("--board-marker", type=float, default=0.03, help="side of a marker [m]")
    g.add_argument("--board-dictionary", default="DICT_5X5_100", help="OpenCV ArUco dictionary")


def board_from(args: argparse.Namespace):
    from semsafe.perception.hand_eye import CharucoBoard

    try:
        columns, rows = (int(v) for v in args.board_squares.lower().split("x"))
    except ValueError as exc:
        raise FrameError("--board-squares", f"must read COLUMNSxROWS, e.g. 7x5: {exc}") from exc
    return CharucoBoard((columns, rows), args.board_square, args.board_marker, args.board_dictionary)


def add_calibrate_args(p: argparse.ArgumentParser) -> None:
    from semsafe.cli.source_args import add_source_args
    from semsafe.perception.hand_eye import METHODS

    add_source_args(p)
    p.add_argument("-o", "--output", required=True, help="hand-eye JSON to write (for --hand-eye)")
    p.add_argument("--method", choices=METHODS, default="park", help="OpenCV's hand-eye method")
    p.add_argument(
        "--robot", default=None, help="robot of the joint states (default: the recording's, else fr3)"
    )
    add_board_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON document")


def run_calibrate(args: argparse.Namespace) -> int:
    from semsafe.cli.source_args import open_frames
    from semsafe.perception.hand_eye import calibrate_hand_eye
    from semsafe.perception.wrist_camera import tcp_pose

    output_file(args.output, "-o", ".json", make_folder=True)
    board = board_from(args)
    source, _, _ = open_frames(args)
    robot_name = args.robot or (source.robot_info or {}).get("robot", "fr3")

    def views():
        for frame in source:
            if frame.q_robot is None:
                raise FrameError(frame.name, "has no joint positions: the TCP pose of a view comes from them")
            yield tcp_pose(robot_name, frame.q_robot), frame

    result = calibrate_hand_eye(views(), board, args.method)
    doc = {**result.to_document(), "robot": robot_name, "method": args.method, "frames": str(args.frames)}
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    Path(args.output).write_text(json.dumps(doc, indent=1) + "\n")
    if args.json:
        print_json(doc)
        return 0
    X = result.T_tcp_camera
    rpy = Rotation.from_matrix(X[:3, :3]).as_euler("xyz", degrees=True)
    print(f"hand-eye from {result.views} views ({result.skipped} without the board), {args.method}:")
    print(
        f"  T_tcp_camera translation {np.round(X[:3, 3], 4).tolist()} m, rpy {np.round(rpy, 2).tolist()} deg"
    )
    print(
        f"  the board's pose spreads {1000 * result.spread_m:.2f} mm, {result.spread_deg:.3f} deg "
        "over the views"
    )
    print(f"wrote {args.output} (semsafe perceive ... --hand-eye {args.output})")
    return 0
