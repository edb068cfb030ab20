"""Superquadric recovery from noisy, partial clouds (issue 3 benchmark; prints, never asserts).

Shapes: box, cylinder, sphere, ellipsoid, random superquadrics, and two-part composites (an L
bracket, a laptop). Each at Gaussian noise 1, 2 and 5 mm with 7 % outliers, seen whole or
from three camera positions on one side (partial; the fit is told the cameras' positions).
Per shape and condition, means over the seeds unless marked worst: the parameter error as
pose and size, in a form that does not depend on the parametrisation (a box fitted with its
cross-section as a rounded diamond turned 45 degrees is the same box): the fitted surface's
bounding box in the object's frame against the true one, its centre offset and its largest
half-extent error [mm]; Chamfer distance fitted surface <-> true surface (mean and worst; a
union's surface, true or fitted, is its boundary: faces buried inside another part are
neither seen nor measured), coverage of the true surface by the envelope (worst over the
seeds), envelope volume overhead, its floor for a single shape (the overhead of the smallest
uniform growth of the fitted surface that holds the true surface: what any inflation rule of
that fit must pay, known only from the truth), and time per fit of 2,000 points (the fastest
of ``--repeats`` runs of the same fit: on a shared machine one run can take twice as long). Both
surfaces are sampled with 40,000 points, so the metrics' own sampling floor (half the point
spacing) stays below 1 mm.

Run: python benchmarks/superquadric_fit.py [--seeds N] [--first-seed S] [--shapes box ...] [--noise 1 2 5]
     [--repeats R]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from semsafe.geometry.fitting.single_fit import grown_to_contain
from semsafe.geometry.fitting.union_fit import fit_union, load_kernels
from semsafe.geometry.rotations import rpy_to_matrix
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.geometry.shapes.surface_sampling import camera_facing, corrupt, sample_union

DENSE = 40_000
CAMERAS = np.array([[0.0, -0.6, 0.8], [0.6, -0.6, 0.6], [-0.6, -0.4, 0.7]])


def shapes(rng: np.random.Generator) -> dict[str, list]:
    rot = Rotation.random(random_state=rng).as_matrix()
    return {
        "box": [Primitive("box", (0.2, 0.12, 0.08), np.zeros(3), rot)],
        "cylinder": [Primitive("cylinder", (0.05, 0.16), np.zeros(3), rot)],
        "sphere": [Primitive("sphere", (0.08,), np.zeros(3), rot)],
        "ellipsoid": [Superquadric(np.zeros(3), rot, np.array([0.12, 0.08, 0.05]), np.array([1.0, 1.0]))],
        "random sq": [Superquadric(np.zeros(3), rot, rng.uniform(0.04, 0.12, 3), rng.uniform(0.2, 1.6, 2))],
        "L bracket": [
            Primitive("box", (0.3, 0.05, 0.05), np.array([0.15, 0, 0.025]), np.eye(3)),
            Primitive("box", (0.05, 0.05, 0.25), np.array([0.025, 0, 0.15]), np.eye(3)),
        ],
        "laptop": [
            Primitive("box", (0.32, 0.22, 0.02), np.array([0.0, 0.0, 0.01]), np.eye(3)),
            Primitive("box", (0.32, 0.01, 0.21), np.array([0.0, 0.11, 0.105]), rpy_to_matrix([-0.2, 0, 0])),
        ],
    }


def pose_and_size_error(fitted: np.ndarray, true: np.ndarray, frame: np.ndarray) -> tuple[float, float]:
    """Centre offset and largest half-extent error [m] of the bounding box of surface samples
    ``fitted`` (N, 3) against that of ``true`` (M, 3), both boxes in the object's ``frame``
    (3, 3; columns its axes)."""
    boxes = [np.array([(p @ frame).min(axis=0), (p @ frame).max(axis=0)]) for p in (fitted, true)]
    centres = [b.mean(axis=0) for b in boxes]
    halves = [(b[1] - b[0]) / 2 for b in boxes]
    return float(np.linalg.norm(centres[0] - centres[1])), float(np.abs(halves[0] - halves[1]).max())


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--shapes", nargs="+", help="names of the shapes to run (default: all)")
    parser.add_argument("--noise", nargs="+", type=float, default=[1.0, 2.0, 5.0], help="noise std [mm]")
    parser.add_argument(
        "--repeats", type=int, default=1, help="time every fit this many times and keep the fastest"
    )
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats must be at least 1, got {args.repeats}")
    print(
        f"{'shape':10s} {'noise':>6s} {'view':>8s} {'parts':>5s} {'centre [mm]':>11s} {'size [mm]':>9s} "
        f"{'chamfer [mm]':>13s} {'worst':>6s} {'coverage [%]':>13s} {'overhead [%]':>13s} {'floor [%]':>10s} "
        f"{'fit [ms]':>9s}"
    )
    load_kernels()
    for name in args.shapes or shapes(np.random.default_rng(0)):
        for noise in np.array(args.noise) * 1e-3:
            for partial in (False, True):
                rows = []
                for seed in range(args.first_seed, args.first_seed + args.seeds):
                    rng = np.random.default_rng(seed)
                    parts = shapes(rng)[name]
                    surface, normals = sample_union(parts, DENSE // len(parts), rng)
                    seen = surface[camera_facing(surface, normals, CAMERAS)] if partial else surface
                    seen = seen[rng.choice(len(seen), 2000, replace=False)]
                    cloud = corrupt(seen, noise, 0.07, rng)
                    fit_ms = np.inf
                    for _ in range(args.repeats):  # the same fit each time (deterministic)
                        t0 = time.perf_counter()
                        union = fit_union(
                            cloud,
                            max_parts=4 if len(parts) > 1 else 1,
                            seed=seed,
                            viewpoints=CAMERAS if partial else None,
                        )
                        fit_ms = min(fit_ms, (time.perf_counter() - t0) * 1e3)
                    fitted = sample_union([p.fitted for p in union.parts], DENSE // len(union.parts), rng)[0]
                    chamfer = 0.5 * (
                        cKDTree(surface).query(fitted)[0].mean() + cKDTree(fitted).query(surface)[0].mean()
                    )
                    centre_error, size_error = pose_and_size_error(fitted, surface, parts[0].rotation)
                    floor = np.nan
                    if len(union.parts) == 1:
                        fit = union.parts[0]  # grown from the envelope's base: the fit, its edges kept sharp
                        sq, sharp = fit.fitted, fit.envelope.epsilon
                        base = Superquadric(sq.center, sq.rotation, sq.scale, sharp)
                        grown = grown_to_contain(base, surface, fit.distances(surface))
                        floor = grown.volume() / fit.fitted.volume() - 1.0
                    rows.append(
                        (
                            len(union.parts),
                            centre_error * 1e3,
                            size_error * 1e3,
                            chamfer * 1e3,
                            union.coverage(surface) * 100,
                            union.volume_overhead * 100,
                            floor * 100,
                            fit_ms,
                        )
                    )
                r = np.mean(rows, axis=0)
                worst_cov = min(row[4] for row in rows)
                worst_chamfer = max(row[3] for row in rows)
                print(
                    f"{name:10s} {noise * 1e3:4.0f}mm {'partial' if partial else 'whole':>8s} {r[0]:5.1f} "
                    f"{r[1]:11.2f} {r[2]:9.2f} {r[3]:13.2f} {worst_chamfer:6.2f} {worst_cov:13.2f} "
                    f"{r[5]:13.1f} {'-' if np.isnan(r[6]) else f'{r[6]:.1f}':>10s} {r[7]:9.1f}"
                )


if __name__ == "__main__":
    main()
