"""Reading a long ROS bag as a frame source: frames per second and memory (issue 33; prints,
never asserts).

Renders a few views of a shipped scene (the arm in view, sensor noise), writes a bag of
``--frames`` frames cycling through them (each with its own stamp, pose and joint states, as a
recording at 30 Hz), then reads it back through ``open_source`` in a fresh process, as
``semsafe perceive`` does: each frame decoded (colour, depth, masks), paired by stamp, posed
from ``/tf`` and handed on. Prints the frames per second of the read, and the process's resident
memory at every tenth of the bag and at its peak: flat when the reader streams.

Run: python benchmarks/bag_streaming.py [--frames 2000] [--storage mcap|sqlite3|ros1]
     [--width 640 --height 480] [--work DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

SCENE = Path(__file__).resolve().parents[1] / "src/semsafe/sim/scenes/cluttered_desk.yaml"


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def _peak_mb() -> float:
    """The process's peak resident memory [MB] (VmHWM: unlike ``ru_maxrss``, not carried over
    from the parent this process was forked from)."""
    with open("/proc/self/status") as f:
        line = next(x for x in f if x.startswith("VmHWM:"))
    return int(line.split()[1]) / 1024


def read(bag: str) -> dict:
    """Stream the bag once; frames per second and memory (run in its own process)."""
    from semsafe.perception.frame_source import open_source

    t0 = time.perf_counter()
    source = open_source(bag)
    opened = time.perf_counter() - t0
    total = source.expected_frames
    rss, count, pixels = [], 0, 0
    t1 = time.perf_counter()
    for frame in source:
        count += 1
        pixels += int(frame.valid.sum())
        if count % max(total // 10, 1) == 0:
            rss.append(round(_rss_mb(), 1))
    seconds = time.perf_counter() - t1
    peak = _peak_mb()
    return {
        "frames": count,
        "open_s": round(opened, 2),
        "read_s": round(seconds, 2),
        "fps": round(count / seconds, 1),
        "rss_mb_every_tenth": rss,
        "peak_rss_mb": round(peak, 1),
        "valid_pixels": pixels,
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--frames", type=int, default=2000)
    p.add_argument("--storage", choices=("mcap", "sqlite3", "ros1"), default="mcap")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--views", type=int, default=20, help="rendered views the bag cycles through")
    p.add_argument("--work", default=None, help="folder for the bag (default: a temporary one)")
    p.add_argument("--read", default=None, help=argparse.SUPPRESS)  # the reading process
    args = p.parse_args()
    if args.read:
        print(json.dumps(read(args.read)))
        return
    os.environ.setdefault("MUJOCO_GL", "egl")
    from semsafe.perception.bag_writer import write_bag
    from semsafe.sim.camera import render_scene
    from semsafe.world.scene import load_scene

    work = Path(args.work or tempfile.mkdtemp(prefix="bag_streaming_"))
    work.mkdir(parents=True, exist_ok=True)
    bag = work / ("recording.bag" if args.storage == "ros1" else f"recording_{args.storage}")
    scene = load_scene(SCENE)
    t0 = time.perf_counter()
    views = render_scene(scene, args.views, args.width, args.height, seed=0)
    print(f"rendered {len(views)} views ({args.width}x{args.height}) in {time.perf_counter() - t0:.1f} s")
    frames = (replace(views[i % len(views)], time=i / 30.0) for i in range(args.frames))
    robot = {"robot": scene.robot, "held": None}
    t0 = time.perf_counter()
    write_bag(bag, frames, args.storage, robot)
    size = sum(f.stat().st_size for f in bag.rglob("*")) if bag.is_dir() else bag.stat().st_size
    print(f"wrote {args.frames} frames to {bag} ({size / 2**30:.2f} GiB) in {time.perf_counter() - t0:.1f} s")
    out = subprocess.run(
        [sys.executable, __file__, "--read", str(bag)], capture_output=True, text=True, check=True
    ).stdout
    r = json.loads(out.strip().splitlines()[-1])
    print(f"read {r['frames']} frames in {r['read_s']} s (opened in {r['open_s']} s): {r['fps']} frames/s")
    print(f"resident memory [MB] at every tenth: {r['rss_mb_every_tenth']}; peak {r['peak_rss_mb']} MB")


if __name__ == "__main__":
    main()
