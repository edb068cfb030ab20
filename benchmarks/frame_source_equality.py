"""The same recording in every format perceives the same map (issue 33; prints, never asserts).

Renders a shipped scene once as a frame folder (``semsafe render``), writes it again as a ROS 2
bag (MCAP and SQLite), a ROS 1 bag and a TUM RGB-D folder, runs ``semsafe perceive`` on each,
and compares every map with the folder's: the objects (names, labels, point counts) and every
envelope's gauge F (objects' and relation regions') at 4,000 points of the workspace, the
largest difference relative to F (a superquadric has more than one parameter set for a shape,
so shapes are compared, not parameters).

Run: python benchmarks/frame_source_equality.py [--scene FILE] [--views N] [--work DIR]
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

import numpy as np

SCENES = Path(__file__).resolve().parents[1] / "src/semsafe/sim/scenes"
COPIES = {"mcap": "bag_mcap", "sqlite3": "bag_sqlite3", "ros1": "recording.bag", "tum": "tum"}


def gauges(safety_map, points: np.ndarray) -> dict:
    """Every envelope's gauge at ``points``, keyed by (object or region, part index)."""
    out = {
        (o.name, o.label, k): p.envelope().gauge(points)[0]
        for o in safety_map.objects
        for k, p in enumerate(o.parts)
    }
    for r in safety_map.regions:
        out.update({(r.obj, r.relation, k): p.envelope().gauge(points)[0] for k, p in enumerate(r.parts)})
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--scene", default=str(SCENES / "laptop_books_cup_of_water.yaml"))
    p.add_argument("--views", type=int, default=16)
    p.add_argument("--held", default="cup of water")
    p.add_argument("--work", default=None)
    args = p.parse_args()
    os.environ.setdefault("MUJOCO_GL", "egl")
    from semsafe.cli.main import main as semsafe
    from semsafe.perception.bag_writer import write_bag
    from semsafe.perception.frame_folder import load_frames, load_robot_info
    from semsafe.perception.tum_rgbd import write_tum
    from semsafe.world.safety_map import load_safety_map

    work = Path(args.work or tempfile.mkdtemp(prefix="source_equality_"))
    folder = work / "frames"
    assert semsafe(["--quiet", "render", args.scene, "-o", str(folder), "--views", str(args.views)]) == 0
    frames, robot = load_frames(folder), load_robot_info(folder)
    for fmt, name in COPIES.items():
        if fmt == "tum":
            write_tum(work / name, frames, robot)
        else:
            write_bag(work / name, frames, fmt, robot)
    maps = {}
    for name in ("frames", *COPIES.values()):
        argv = ["--quiet", "perceive", str(work / name), "--held", args.held, "-o", str(work / f"map_{name}")]
        assert semsafe(argv) == 0
        maps[name] = load_safety_map(work / f"map_{name}")
    points = np.random.default_rng(0).uniform([0.1, -0.6, 0.0], [0.9, 0.6, 1.2], (4000, 3))
    reference = gauges(maps["frames"], points)
    objects = [(o.name, o.label, o.point_count) for o in maps["frames"].objects]
    print(f"{Path(args.scene).name}, {args.views} views: {len(objects)} objects, {len(reference)} envelopes")
    for fmt, name in COPIES.items():
        other = gauges(maps[name], points)
        same_objects = [(o.name, o.label, o.point_count) for o in maps[name].objects] == objects
        if other.keys() != reference.keys():
            print(f"  {fmt:8s} objects equal {same_objects}; envelopes differ in number or names")
            continue
        worst = max(
            float(np.max(np.abs(other[k] - reference[k]) / np.maximum(np.abs(reference[k]), 1e-9)))
            for k in reference
        )
        print(f"  {fmt:8s} objects equal {same_objects}; largest relative gauge difference {worst:.2e}")


if __name__ == "__main__":
    main()
