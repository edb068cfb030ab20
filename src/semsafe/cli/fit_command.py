"""``semsafe fit POINTS|MAP_DIR [--relation R] [--max-parts K] [--restarts K] [--fit-points N] [--support-z Z]
[--workers W] [--viewpoint X Y Z ...] [--json]``.

A folder (a safety map with its clouds, or an object map of ``semsafe map``) fits every object's
cloud (in ``--workers`` processes), each reported under its name with its fit time and coverage,
and the wall time of the whole map."""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

import numpy as np

from semsafe.cli.report import print_json
from semsafe.exceptions import PointCloudError
from semsafe.geometry.fitting.cloud_envelope import CloudEnvelope, fit_clouds
from semsafe.geometry.fitting.union_fit import load_kernels
from semsafe.geometry.pointcloud_io import load_points
from semsafe.geometry.rotations import matrix_to_rpy
from semsafe.world.envelope_regions import envelope_region

log = logging.getLogger(__name__)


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


def _superquadrics(envelopes) -> list[dict]:
    return [
        {
            "center": e.center.tolist(),
            "rotation": e.rotation.tolist(),
            "scale": e.scale.tolist(),
            "epsilon": e.epsilon.tolist(),
        }
        for e in envelopes
    ]


def _cloud_doc(cloud: CloudEnvelope) -> dict:
    """An object cloud's envelopes (``fit_cloud``: a subsample, then grown to hold the whole
    cloud); ``coverage`` is the fraction of the cloud's dense points inside them."""
    fitted = [p.fitted for p in cloud.union.parts]
    return {
        "superquadrics": _superquadrics(cloud.envelopes),
        "coverage": cloud.coverage,
        "volume_overhead": sum(e.volume() for e in cloud.envelopes) / sum(f.volume() for f in fitted) - 1.0,
        "fit_ms": 1e3 * cloud.fit_s,
        "points": cloud.points,
        "fitted_points": cloud.fitted_points,
        "grounded": cloud.grounded,
        "unseen_ends": cloud.unseen,
    }


def _relation_doc(cloud: CloudEnvelope, args: argparse.Namespace) -> dict:
    """The region of ``--relation`` to the cloud's envelopes, in closed form (``envelope_regions``);
    ``coverage`` is that of the envelopes it is built from, ``fit_ms`` the cloud's fit plus the
    regions'. (A region holds its exact region by construction: it has no overhead to report.)"""
    t0 = time.perf_counter()
    regions = [r for e in cloud.envelopes for r in envelope_region(e, args.relation)]
    doc = {
        "superquadrics": _superquadrics(regions),
        "coverage": cloud.coverage,
        "fit_ms": 1e3 * (cloud.fit_s + time.perf_counter() - t0),
        "points": cloud.points,
    }
    if not regions:
        doc["note"] = f"the {args.relation} region of this cloud is empty"
    return doc


def _print(doc: dict) -> None:
    overhead = f", volume overhead {100 * doc['volume_overhead']:.1f} %" if "volume_overhead" in doc else ""
    print(
        f"{len(doc['superquadrics'])} superquadric(s) from {doc['points']} points in {doc['fit_ms']:.1f} ms; "
        f"coverage {100 * doc['coverage']:.2f} %{overhead}"
    )
    for k, sq in enumerate(doc["superquadrics"]):
        centre, scale = np.round(sq["center"], 4).tolist(), np.round(sq["scale"], 4).tolist()
        rpy = np.round(matrix_to_rpy(np.array(sq["rotation"])), 4).tolist()
        eps = np.round(sq["epsilon"], 3).tolist()
        print(f"  part {k}: centre {centre} rpy {rpy} scale {scale} epsilon {eps}")


def run_fit(args: argparse.Namespace) -> int:
    """Fit the cloud, or every object of a map folder, and print the envelopes. The compiled
    kernels are loaded first (``load_kernels``), so ``fit_ms`` times the fit alone."""
    clouds = _clouds(args.points)
    if args.viewpoint is None:
        log.warning(
            "no --viewpoint: the cloud is taken as seen from all round, so its envelope holds the points "
            "and only the fit's guess of their unseen side; give the cameras' positions to hold the space "
            "no camera saw"
        )
    load_kernels()
    single = not Path(args.points).is_dir()
    t0 = time.perf_counter()
    envelopes = fit_clouds(
        [pts for _, pts in clouds],
        args.max_parts,
        args.seed,
        args.viewpoint,
        args.fit_points,
        args.support_z,
        args.workers,
        args.restarts,
    )
    document = _cloud_doc if args.relation is None else lambda cloud: _relation_doc(cloud, args)
    fits = {name: document(cloud) for (name, _), cloud in zip(clouds, envelopes, strict=True)}
    wall_ms = (time.perf_counter() - t0) * 1e3
    if args.json:
        print_json(next(iter(fits.values())) if single else {"objects": fits, "wall_ms": wall_ms})
        return 0
    for name, doc in fits.items():
        if not single:
            print(f"{name}:")
        _print(doc)
    if not single:
        print(f"{len(fits)} objects fitted in {wall_ms / 1e3:.2f} s ({args.workers} worker(s))")
    return 0
