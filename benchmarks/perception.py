"""Object maps from rendered RGB-D sweeps against the scene files' ground truth (prints only).

For every scene: ``--views`` noisy 640 x 480 frames (``semsafe render``'s sweep and depth
noise, the arm hidden), mapped with each segmenter. A map object belongs to the true object
that holds the largest share of its points within 1 cm of the true surface; below half it is
spurious, and when another true object holds more than a fifth of its points it has merged
them (``sim.perception_score.point_owners``). Per scene:
objects found / missed / spurious, objects split into several map objects, merges, label
accuracy (oracle), the Chamfer distance between each fused cloud and its true surface (mean
of fused -> true and true -> fused, the true surface sampled where some frame saw it:
in the image, unoccluded, with a depth reading), and mapping frames per second
(segmentation + fusion, rendering excluded).

Run: python benchmarks/perception.py [--views 60] [--scenes NAME ...] [--segmenters ...]
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from scipy.spatial import cKDTree

from semsafe.geometry.shapes.surface_sampling import sample_surface
from semsafe.perception.fusion import build_map
from semsafe.perception.segmentation import make_segmenter
from semsafe.sim.camera import render_scene
from semsafe.sim.perception_score import point_owners
from semsafe.sim.scenes import shipped_scenes
from semsafe.world.scene import load_scene

COLUMNS = ("objects", "found", "missed", "spurious", "split", "merged")
WIDTHS = (7, 5, 6, 8, 5, 6)


def visible(points: np.ndarray, frames) -> np.ndarray:
    """Mask of ``points`` (N, 3) that some frame saw: inside its image, in front of it, and
    within 1 cm of its depth reading (not occluded, not missing)."""
    seen = np.zeros(len(points), dtype=bool)
    for f in frames:
        T = np.linalg.inv(f.T_world_camera)
        cam = points @ T[:3, :3].T + T[:3, 3]
        z = cam[:, 2]
        front = z > 0.05
        u = np.round(f.intrinsics[0, 0] * cam[:, 0] / np.where(front, z, 1) + f.intrinsics[0, 2]).astype(int)
        v = np.round(f.intrinsics[1, 1] * cam[:, 1] / np.where(front, z, 1) + f.intrinsics[1, 2]).astype(int)
        h, w = f.depth.shape
        inside = front & (u >= 0) & (u < w) & (v >= 0) & (v < h)
        reading = np.zeros(len(points))
        reading[inside] = f.depth[v[inside], u[inside]]
        seen |= inside & (reading > 0) & (np.abs(reading - z) < 0.01)
    return seen


def evaluate(scene, object_map, frames, rng) -> dict:
    names = [o.name for o in scene.objects]
    parts = {o.name: o.parts for o in scene.objects}
    owner, holders = point_owners([o.points for o in object_map.objects], scene)
    spurious = owner.count(None)
    merges = sum(n is not None and len(h) > 1 for n, h in zip(owner, holders, strict=True))
    found = {n for n in owner if n is not None}
    labels_ok = [o.label == n for o, n in zip(object_map.objects, owner, strict=True) if n is not None]
    chamfers = []
    for name in sorted(found):  # a split object's map objects together make its fused cloud
        fused = np.vstack([o.points for o, n in zip(object_map.objects, owner, strict=True) if n == name])
        true_pts = np.vstack([sample_surface(p, 4000, rng)[0] for p in parts[name]])
        seen = true_pts[visible(true_pts, frames)]
        to_true = np.min([np.abs(p.signed_distance(fused)) for p in parts[name]], axis=0).mean()
        to_fused = cKDTree(fused).query(seen)[0].mean() if len(seen) else 0.0
        chamfers.append(0.5 * (to_true + to_fused))
    return {
        "objects": len(names),
        "found": len(found),
        "missed": len(names) - len(found),
        "spurious": spurious,
        "split": sum(owner.count(n) > 1 for n in found),
        "merged": merges,
        "label_accuracy": float(np.mean(labels_ok)) if labels_ok else 0.0,
        "chamfer_mm": 1e3 * float(np.mean(chamfers)) if chamfers else float("nan"),
        "chamfer_max_mm": 1e3 * float(np.max(chamfers)) if chamfers else float("nan"),
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--views", type=int, default=60)
    parser.add_argument("--scenes", nargs="+", default=None, help="scene names (default: all shipped)")
    parser.add_argument("--segmenters", nargs="+", default=["tabletop", "oracle"])
    args = parser.parse_args()
    paths = [p for p in shipped_scenes() if args.scenes is None or p.stem in args.scenes]
    print(
        f"{'scene':36s} {'segmenter':9s} {'objects':>7s} {'found':>5s} {'missed':>6s} {'spurious':>8s} "
        f"{'split':>5s} {'merged':>6s} {'labels':>6s} {'chamfer':>8s} {'worst':>6s} {'fps':>5s}"
    )
    for path in paths:
        scene = load_scene(path)
        frames = render_scene(scene, views=args.views, show_robot=False)
        for name in args.segmenters:
            object_map, fps = build_map(frames, make_segmenter(name))
            r = evaluate(scene, object_map, frames, np.random.default_rng(0))
            labels = f"{100 * r['label_accuracy']:5.0f}%" if name == "oracle" else "     -"
            counts = " ".join(f"{r[k]:{w}d}" for k, w in zip(COLUMNS, WIDTHS, strict=True))
            chamfer = f"{r['chamfer_mm']:6.2f}mm {r['chamfer_max_mm']:6.2f}"
            print(f"{path.stem:36s} {name:9s} {counts} {labels} {chamfer} {fps:5.1f}", flush=True)


if __name__ == "__main__":
    main()
