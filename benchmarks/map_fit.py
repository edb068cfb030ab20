"""Envelopes of a real map's clouds: render, map and fit a whole scene (issue 20; prints, never asserts).

Renders the 17-object ``cluttered_desk`` (60 views, sensor noise), maps it with the oracle
segmenter (``semsafe map``), then fits every object's fused cloud (``fit_clouds``: a
2,000-point subsample, the envelopes grown to hold every dense point of the full cloud and,
resting on the table at z = 0, the filled-in foot), with one worker process and with one per
core, each not told and told the cameras (their positions and image bounds: then the envelopes
hold the unseen space, ``unseen_space``). Per object: points, parts, fit time, coverage of the
full cloud's dense points, whether the foot was filled in, and the gap between the envelope's
lowest point and the table top (negative: it reaches into the table by that much). Then the
total wall time per worker count.

Run: python benchmarks/map_fit.py [--scene FILE] [--views N] [--work DIR]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from semsafe.cli.main import main as semsafe
from semsafe.geometry.fitting.cloud_envelope import fit_clouds
from semsafe.geometry.fitting.union_fit import load_kernels
from semsafe.geometry.fitting.viewpoint import Viewpoint
from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.perception.frame_folder import iter_frames
from semsafe.perception.object_map import load_map

SCENES = Path(__file__).resolve().parents[1] / "src/semsafe/sim/scenes"


def lowest_point(envelopes: tuple[Superquadric, ...], n: int = 4000) -> float:
    """The lowest z [m] of the union's surfaces (sampled)."""
    rng = np.random.default_rng(0)
    from semsafe.geometry.shapes.surface_sampling import sample_superquadric

    return min(float(sample_superquadric(e, n, rng)[0][:, 2].min()) for e in envelopes)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--scene", default=str(SCENES / "cluttered_desk.yaml"))
    parser.add_argument("--views", type=int, default=60)
    parser.add_argument(
        "--work", default=None, help="folder for the frames and the map (default: a temporary one)"
    )
    args = parser.parse_args()
    os.environ.setdefault("MUJOCO_GL", "egl")
    work = Path(args.work or tempfile.mkdtemp(prefix="semsafe-map-fit-"))
    frames, map_dir = work / "frames", work / "map"
    if not (map_dir / "index.json").exists():
        t0 = time.perf_counter()
        semsafe(["render", args.scene, "-o", str(frames), "--views", str(args.views)])
        semsafe(["map", str(frames), "-o", str(map_dir), "--segmenter", "oracle"])
        print(f"rendered and mapped in {time.perf_counter() - t0:.1f} s ({work})")
    objects = load_map(map_dir).objects
    clouds = [o.points for o in objects]
    viewpoints = [Viewpoint.of_frame(f) for f in iter_frames(frames)] if frames.exists() else None
    load_kernels()
    for views, workers in [(v, w) for v in (None, viewpoints) for w in sorted({1, os.cpu_count() or 1})]:
        t0 = time.perf_counter()
        fits = fit_clouds(clouds, max_parts=4, seed=0, viewpoints=views, support_z=0.0, workers=workers)
        wall = time.perf_counter() - t0
        told = "not told the cameras" if views is None else f"told the {len(views)} cameras (unseen space)"
        print(f"\n{workers} worker(s), {told}: {len(fits)} objects in {wall:.2f} s wall")
        print(
            f"{'object':14s} {'points':>7s} {'parts':>5s} {'fit [ms]':>9s} {'coverage':>9s} {'foot':>5s} "
            f"{'lowest [mm]':>11s}"
        )
        for o, fit in zip(objects, fits, strict=True):
            low = 1e3 * lowest_point(fit.envelopes)
            print(
                f"{o.name:14s} {fit.points:7d} {len(fit.envelopes):5d} {1e3 * fit.fit_s:9.1f} "
                f"{fit.coverage:9.4f} {'yes' if fit.grounded else 'no':>5s} {low:11.1f}"
            )


if __name__ == "__main__":
    main()
