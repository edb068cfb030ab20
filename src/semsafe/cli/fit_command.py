"""``semsafe fit POINTS [--relation R] [--max-parts K] [--viewpoint X Y Z ...] [--json]``."""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from semsafe.geometry.pointcloud_io import load_points
from semsafe.geometry.relation_clouds import fit_relation
from semsafe.geometry.superquadric_union import fit_union, load_kernels


def run_fit(args: argparse.Namespace) -> int:
    """Fit the cloud (or its relation region) and print the envelopes. ``fit_ms`` is the fit
    alone: the compiled kernels are loaded first (``load_kernels``)."""
    points = load_points(args.points)
    load_kernels()
    t0 = time.perf_counter()
    if args.relation is None:
        union = fit_union(points, args.max_parts, args.seed, viewpoints=args.viewpoint)
    else:
        union = fit_relation(points, args.relation, max_parts=args.max_parts, seed=args.seed)
    fit_ms = (time.perf_counter() - t0) * 1e3
    if union is None:
        doc = {
            "superquadrics": [],
            "coverage": 1.0,
            "volume_overhead": 0.0,
            "fit_ms": fit_ms,
            "note": f"the {args.relation} region of this cloud is empty",
        }
    else:
        # Inliers of the fitted cloud (the input, or for a relation its extruded region cloud)
        # inside the union; each part's fit reports the same for its own points.
        coverage = min(p.coverage for p in union.parts)
        doc = {
            "superquadrics": [
                {
                    "center": e.center.tolist(),
                    "rotation": e.rotation.tolist(),
                    "scale": e.scale.tolist(),
                    "epsilon": e.epsilon.tolist(),
                }
                for e in union.envelopes
            ],
            "coverage": coverage,
            "volume_overhead": union.volume_overhead,
            "fit_ms": fit_ms,
        }
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    print(
        f"{len(doc['superquadrics'])} superquadric(s) from {len(points)} points in {fit_ms:.1f} ms; "
        f"coverage {100 * doc['coverage']:.2f} %, volume overhead {100 * doc['volume_overhead']:.1f} %"
    )
    for k, sq in enumerate(doc["superquadrics"]):
        centre, scale = np.round(sq["center"], 4).tolist(), np.round(sq["scale"], 4).tolist()
        print(f"  part {k}: centre {centre} scale {scale} epsilon {np.round(sq['epsilon'], 3).tolist()}")
    return 0
