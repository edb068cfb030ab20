"""``semsafe fit POINTS|MAP_DIR [--relation R] [--max-parts K] [--viewpoint X Y Z ...] [--json]``.

A folder (a safety map with its clouds, or an object map of ``semsafe map``) fits every object's
cloud in turn, each reported under its name."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from semsafe.cli.progress import Progress
from semsafe.cli.report import print_json
from semsafe.exceptions import PointCloudError
from semsafe.geometry.pointcloud_io import load_points
from semsafe.geometry.relation_clouds import fit_relation
from semsafe.geometry.superquadric_union import fit_union, load_kernels


def _clouds(source: str) -> list[tuple[str, np.ndarray]]:
    """(name, points) of a cloud file, or of every object of a map folder."""
    path = Path(source)
    if not path.is_dir():
        return [(path.name, load_points(path))]
    from semsafe.world.safety_map import is_safety_map, load_safety_map

    if is_safety_map(path):
        objects = [(o.name, o.points) for o in load_safety_map(path).objects]
        missing = [name for name, pts in objects if pts is None]
        if missing:
            raise PointCloudError(source, f"the map keeps no cloud of {', '.join(missing)}")
        return objects
    from semsafe.perception.object_map import load_map

    return [(o.name, o.points) for o in load_map(path).objects]


def _fit_one(points: np.ndarray, args: argparse.Namespace) -> dict:
    """Fit the cloud (or its relation region); ``fit_ms`` is the fit alone."""
    t0 = time.perf_counter()
    if args.relation is None:
        union = fit_union(points, args.max_parts, args.seed, viewpoints=args.viewpoint)
    else:
        union = fit_relation(points, args.relation, max_parts=args.max_parts, seed=args.seed)
    fit_ms = (time.perf_counter() - t0) * 1e3
    if union is None:
        return {
            "superquadrics": [],
            "coverage": 1.0,
            "volume_overhead": 0.0,
            "fit_ms": fit_ms,
            "points": len(points),
            "note": f"the {args.relation} region of this cloud is empty",
        }
    # Inliers of the fitted cloud (the input, or for a relation its extruded region cloud)
    # inside the union; each part's fit reports the same for its own points.
    return {
        "superquadrics": [
            {
                "center": e.center.tolist(),
                "rotation": e.rotation.tolist(),
                "scale": e.scale.tolist(),
                "epsilon": e.epsilon.tolist(),
            }
            for e in union.envelopes
        ],
        "coverage": min(p.coverage for p in union.parts),
        "volume_overhead": union.volume_overhead,
        "fit_ms": fit_ms,
        "points": len(points),
    }


def _print(doc: dict) -> None:
    print(
        f"{len(doc['superquadrics'])} superquadric(s) from {doc['points']} points in {doc['fit_ms']:.1f} ms; "
        f"coverage {100 * doc['coverage']:.2f} %, volume overhead {100 * doc['volume_overhead']:.1f} %"
    )
    for k, sq in enumerate(doc["superquadrics"]):
        centre, scale = np.round(sq["center"], 4).tolist(), np.round(sq["scale"], 4).tolist()
        print(f"  part {k}: centre {centre} scale {scale} epsilon {np.round(sq['epsilon'], 3).tolist()}")


def run_fit(args: argparse.Namespace) -> int:
    """Fit the cloud, or every object of a map folder, and print the envelopes. The compiled
    kernels are loaded first (``load_kernels``), so ``fit_ms`` times the fit alone."""
    clouds = _clouds(args.points)
    load_kernels()
    single = not Path(args.points).is_dir()
    progress = Progress(len(clouds), "objects fitted", enabled=not (args.json or single))
    fits = {}
    for name, points in clouds:
        fits[name] = _fit_one(points, args)
        progress(len(fits))
    if args.json:
        print_json(next(iter(fits.values())) if single else {"objects": fits})
        return 0
    for name, doc in fits.items():
        if not single:
            print(f"{name}:")
        _print(doc)
    return 0
