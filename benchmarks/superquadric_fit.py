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
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull, cKDTree
from scipy.spatial.transform import Rotation

from semsafe.geometry.fitting.cloud_envelope import FIT_POINTS, fit_cloud, grounded
from semsafe.geometry.fitting.single_fit import grown_to_contain, sparse_outliers
from semsafe.geometry.fitting.union_fit import fit_union, inside_union, load_kernels, outside_hull_fraction
from semsafe.geometry.fitting.unseen_space import unseen_ends
from semsafe.geometry.rotations import rpy_to_matrix
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.geometry.shapes.single_view import KINDS, single_view_case
from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.geometry.shapes.surface_sampling import (
    camera_facing,
    corrupt,
    even_subsample,
    sample_superquadric,
    sample_union,
)

DENSE = 40_000
SCALES = (0.01, 0.1, 10.0, 100.0)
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


def _outside_mm(
    envelopes: list[Superquadric], truth: np.ndarray, rng: np.random.Generator
) -> tuple[float, float]:
    """(coverage, farthest distance [mm] outside) of the true surface samples ``truth`` against
    the union of ``envelopes`` (the distance to dense samples of their surfaces)."""
    inside = inside_union(envelopes, truth)
    if inside.all():
        return 1.0, 0.0
    surface = np.vstack([sample_superquadric(e, 40_000, rng)[0] for e in envelopes])
    return float(inside.mean()), 1e3 * float(cKDTree(surface).query(truth[~inside])[0].max())


def _held_hull_volume(cloud: np.ndarray, camera: np.ndarray, seed: int) -> float:
    """Volume [m^3] of the convex hull of what ``fit_cloud`` (told ``camera``, resting on z = 0)
    makes its envelopes hold: the cloud's dense points, the foot filled in down to the table and
    the far ends of the unseen space. No convex envelope that holds them is smaller."""
    rng = np.random.default_rng(seed)
    sample = cloud if len(cloud) <= FIT_POINTS else cloud[rng.choice(len(cloud), FIT_POINTS, replace=False)]
    foot = grounded(sample, 0.0)[len(sample) :]
    hidden, _ = unseen_ends(sample[~sparse_outliers(sample)], camera, 0.0, seed=seed)
    return ConvexHull(np.vstack([cloud[~sparse_outliers(cloud)], foot, hidden])).volume


def single_view_table(args: argparse.Namespace) -> None:
    """One camera, resting objects (module doc): the envelope told the camera (the unseen space
    held) against the same fit not told it; for the envelope told it, the convex hull of what it
    holds (``_held_hull_volume``), the floor of any convex envelope under the same guarantee."""
    print(
        f"{'kind':17s} {'noise':>5s} {'':>5s} {'worst coverage [%]':>18s} {'worst outside [mm]':>18s} "
        f"{'volume median':>13s} {'max':>6s} {'misses':>6s} {'held hull median':>16s} {'max':>6s}"
    )
    totals = {True: [], False: []}
    hulls = []
    for kind in KINDS:
        for noise in (0.001, 0.003):
            for told in (True, False):
                rows, held = [], []
                for seed in range(args.first_seed, args.first_seed + args.seeds):
                    case = single_view_case(kind, noise, seed)
                    fit = fit_cloud(case.cloud, 4, seed, case.camera if told else None, support_z=0.0)
                    if told:
                        held.append(_held_hull_volume(case.cloud, case.camera, seed) / case.volume)
                    coverage, outside = _outside_mm(
                        list(fit.envelopes), case.truth, np.random.default_rng(seed)
                    )
                    rows.append((coverage, outside, sum(e.volume() for e in fit.envelopes) / case.volume))
                totals[told] += rows
                hulls += held
                misses = sum(c < 0.999 or o > 1.0 for c, o, _ in rows)
                volumes = [v for *_, v in rows]
                floor = f"{np.median(held):16.2f} {max(held):6.2f}" if told else ""
                print(
                    f"{kind:17s} {noise * 1e3:3.0f}mm {'told' if told else 'blind':>5s} "
                    f"{100 * min(c for c, *_ in rows):18.2f} {max(o for _, o, _ in rows):18.1f} "
                    f"{np.median(volumes):13.2f} {max(volumes):6.2f} {misses:6d} {floor}"
                )
    for told, rows in totals.items():
        volumes = [v for *_, v in rows]
        misses = sum(c < 0.999 or o > 1.0 for c, o, _ in rows)
        print(
            f"{'told the camera' if told else 'not told'}: {misses} of {len(rows)} envelopes miss (< 99.9 % "
            f"of the true surface or > 1 mm outside); volume / solid median {np.median(volumes):.2f}, "
            f"max {max(volumes):.2f} (summed over parts)"
        )
    print(
        f"the convex hull of what the envelopes told the camera hold (the floor of any convex envelope): "
        f"volume / solid median {np.median(hulls):.2f}, max {max(hulls):.2f}; "
        f"over 2x in {sum(h > 2 for h in hulls)} of {len(hulls)}, over 4x in {sum(h > 4 for h in hulls)}"
    )


def scale_table(args: argparse.Namespace) -> None:
    """The same one-camera cloud (and camera) scaled by s: the largest deviation of the fit from
    the metric fit scaled by s, relative to the shape's size."""
    print(f"{'shape':10s} " + " ".join(f"{f'x{s:g}':>10s}" for s in SCALES))
    camera = CAMERAS[:1]
    for name in ("box", "ellipsoid", "L bracket", "laptop"):
        rng = np.random.default_rng(args.first_seed)
        parts = shapes(rng)[name]
        surface, normals = sample_union(parts, DENSE // len(parts), rng)
        seen = surface[camera_facing(surface, normals, camera)]
        cloud = corrupt(seen[rng.choice(len(seen), 2000, replace=False)], 0.002, 0.07, rng)
        max_parts = 4 if len(parts) > 1 else 1
        metric = fit_union(cloud, max_parts, 0, viewpoints=camera)
        size = max(p.envelope.scale.max() for p in metric.parts)
        cells = []
        for scale in SCALES:
            scaled = fit_union(cloud * scale, max_parts, 0, viewpoints=camera * scale)
            if len(scaled.parts) != len(metric.parts):
                cells.append(f"{len(scaled.parts)} parts")
                continue
            deviation = max(
                float(
                    np.abs(
                        np.r_[a.envelope.center, a.envelope.scale] / scale
                        - np.r_[b.envelope.center, b.envelope.scale]
                    ).max()
                )
                for a, b in zip(scaled.parts, metric.parts, strict=True)
            )
            cells.append(f"{deviation / size:.1e}")
        print(f"{name:10s} " + " ".join(f"{c:>10s}" for c in cells))


def union_shapes() -> dict[str, list[Primitive]]:
    """Multi-part solids with a known truth: an L bracket, a T, a mug with a handle, a chair and
    a laptop."""
    eye = np.eye(3)
    base = shapes(np.random.default_rng(0))
    return {
        "L bracket": base["L bracket"],
        "T": [
            Primitive("box", (0.3, 0.05, 0.05), np.array([0.0, 0, 0.275]), eye),
            Primitive("box", (0.05, 0.05, 0.25), np.array([0.0, 0, 0.125]), eye),
        ],
        "mug": [
            Primitive("cylinder", (0.04, 0.1), np.array([0.0, 0, 0.05]), eye),
            Primitive("box", (0.035, 0.012, 0.012), np.array([0.055, 0, 0.085]), eye),
            Primitive("box", (0.035, 0.012, 0.012), np.array([0.055, 0, 0.025]), eye),
            Primitive("box", (0.012, 0.012, 0.072), np.array([0.072, 0, 0.055]), eye),
        ],
        "chair": [
            Primitive("box", (0.4, 0.4, 0.04), np.array([0.0, 0, 0.45]), eye),
            *[
                Primitive("box", (0.04, 0.04, 0.43), np.array([x, y, 0.215]), eye)
                for x in (-0.18, 0.18)
                for y in (-0.18, 0.18)
            ],
            Primitive("box", (0.4, 0.04, 0.4), np.array([0.0, 0.18, 0.67]), eye),
        ],
        "laptop": base["laptop"],
    }


def _hierarchical_ems(checkout: Path, cloud: np.ndarray, own_units: bool = False) -> list[Superquadric]:
    """Hierarchical EMS on ``cloud``: the published Python code (``hierarchical_ems`` of the
    checkout's ``Python/tests/multiquadric_test.py``, read as it is from that file, whose script
    part loads its authors' own files and a viewer, and ``EMS_recovery`` of ``Python/src``, its
    viewer's imports stubbed); its
    clustering radius 4 point spacings and its rescaling on (its defaults, 1.7 and off, are for its
    own clouds' units, and are kept for those: ``own_units``)."""
    import ast
    import sys
    import types

    from sklearn.cluster import DBSCAN

    for name in ("mayavi", "plyfile"):  # its viewer and file reader, which the fit does not use
        sys.modules.setdefault(name, types.ModuleType(name))
    sys.modules["mayavi"].mlab = None
    setattr(np, "int", int)  # noqa: B010 -- the alias its code uses, which NumPy 1.24 removed
    if str(checkout / "Python/src") not in sys.path:
        sys.path.insert(0, str(checkout / "Python/src"))
    from EMS.EMS_recovery import EMS_recovery

    source = (checkout / "Python/tests/multiquadric_test.py").read_text()
    function = next(
        node
        for node in ast.parse(source).body
        if isinstance(node, ast.FunctionDef) and node.name == "hierarchical_ems"
    )
    namespace = {"np": np, "EMS_recovery": EMS_recovery, "DBSCAN": DBSCAN, "print": lambda *a, **k: None}
    exec(compile(ast.Module([function], []), "multiquadric_test.py", "exec"), namespace)
    spacing = float(np.median(cKDTree(cloud).query(cloud, 2)[0][:, 1]))
    options = {} if own_units else {"Eps": 4 * spacing, "Rescale": True}
    _, _, quadrics = namespace["hierarchical_ems"](cloud, **options)
    return [
        Superquadric(q.translation, q.RotM, np.maximum(q.scale, 1e-6), np.clip(q.shape, 0.02, 2.0))
        for q in quadrics
    ]


def union_table(args: argparse.Namespace) -> None:
    """Multi-part solids seen all round (2,000 points, 1 mm noise): parts, mean distance of the
    cloud to the fitted union's surface (semsafe's, and with ``restarts=4``: x4), and the
    fraction of the union's volume (fitted, and envelopes) outside the cloud's hull grown by 5 mm;
    with ``--ems``, hierarchical EMS beside, and EMS's own clouds (cat, dog, turtle; distances and
    margin as if each were 30 cm long)."""
    print(
        f"{'shape':10s} {'method':>6s} {'parts':>5s} {'mean distance [mm]':>18s} {'outside hull [%]':>16s} "
        f"{'envelopes outside [%]':>21s} {'fit [ms]':>8s}"
    )
    clouds = {}
    for name, parts in union_shapes().items():
        rng = np.random.default_rng(args.first_seed)
        surface, _ = sample_union(parts, DENSE // len(parts), rng)
        clouds[name] = corrupt(even_subsample(surface, 2000, 0.003, rng), 0.001, 0.0, rng)
    if args.ems:  # EMS's own multi-part clouds, in its own units
        from semsafe.geometry.pointcloud_io import load_points

        for name in ("cat", "dog", "turtle"):
            clouds[name] = load_points(
                args.ems / f"MATLAB/example_scripts/data/multi_superquadrics/{name}.ply"
            )
    for name, cloud in clouds.items():
        rng = np.random.default_rng(args.first_seed)
        own = name in ("cat", "dog", "turtle")
        margin = 0.005 if not own else 0.005 * float(np.ptp(cloud, axis=0).max()) / 0.3
        methods = {
            "semsafe": lambda c: fit_union(c, 8, args.first_seed),
            "x4": lambda c: fit_union(c, 8, args.first_seed, restarts=4),
        }
        if args.ems:
            methods["EMS"] = lambda c, own=own: _hierarchical_ems(args.ems, c, own)
        for method, fit in methods.items():
            t0 = time.perf_counter()
            result = fit(cloud)
            fit_ms = (time.perf_counter() - t0) * 1e3
            fitted = result if method == "EMS" else [p.fitted for p in result.parts]
            envelopes = None if method == "EMS" else [p.envelope for p in result.parts]
            boundary = sample_union(fitted, DENSE // len(fitted), rng)[0]
            distance = 1e3 * float(cKDTree(boundary).query(cloud)[0].mean())
            distance *= 1.0 if not own else 0.3 / float(np.ptp(cloud, axis=0).max())  # at 30 cm
            outside = 100 * outside_hull_fraction(fitted, cloud, margin, rng)
            env_outside = (
                f"{100 * outside_hull_fraction(envelopes, cloud, margin, rng):.1f}" if envelopes else "-"
            )
            print(
                f"{name:10s} {method:>6s} {len(fitted):5d} {distance:18.2f} {outside:16.1f} "
                f"{env_outside:>21s} {fit_ms:8.0f}"
            )


def region_table(args: argparse.Namespace) -> None:
    """The regions of the fitted envelopes of three shipped scenes' objects (``--geometry
    fitted``), every envelope part and relation: region volume over the exact region's (the
    registry's rule on the part, ``world.region_volume``) and the region's parts."""
    from semsafe.geometry.shapes.fitted_part import FittedPart
    from semsafe.sim.perceived_geometry import fitted_safety_map
    from semsafe.sim.scenes import SCENE_DIR
    from semsafe.world.region_volume import exact_region_volume, union_volume
    from semsafe.world.relation_envelopes import relation_envelopes
    from semsafe.world.relations import RELATIONS
    from semsafe.world.scene import load_scene

    ratios: dict[str, list[float]] = {r: [] for r in RELATIONS}
    counts: dict[str, list[int]] = {r: [] for r in RELATIONS}
    for scene_name in ("balloons_paper_towel_knife", "laptop_books_cup_of_water", "cluttered_desk"):
        scene = load_scene(SCENE_DIR / f"{scene_name}.yaml")
        for obj in fitted_safety_map(scene).objects:
            for part in obj.parts:
                for rel in RELATIONS:
                    exact = exact_region_volume(part.superquadric, rel, scene.workspace, cell=0.004)
                    if exact <= 0.0:
                        continue
                    regions = relation_envelopes([FittedPart(part.superquadric)], rel, scene.workspace)
                    ratios[rel].append(union_volume([r.superquadric for r in regions], cell=0.006) / exact)
                    counts[rel].append(len(regions))
    print(f"{'relation':12s} {'regions':>7s} {'volume / exact median':>21s} {'max':>6s} {'parts each':>10s}")
    for rel in RELATIONS:
        if ratios[rel]:
            print(
                f"{rel:12s} {len(ratios[rel]):7d} {np.median(ratios[rel]):21.2f} {max(ratios[rel]):6.2f} "
                f"{np.mean(counts[rel]):10.2f}"
            )
    every = [x for r in ratios.values() for x in r]
    print(f"all: {len(every)} regions, volume / exact median {np.median(every):.2f}, max {max(every):.2f}")


def recovery_table(args: argparse.Namespace) -> None:
    """The recovery table (module doc)."""
    print(
        f"{'shape':10s} {'noise':>6s} {'view':>8s} {'parts':>5s} {'centre [mm]':>11s} {'size [mm]':>9s} "
        f"{'chamfer [mm]':>13s} {'worst':>6s} {'coverage [%]':>13s} {'overhead [%]':>13s} {'floor [%]':>10s} "
        f"{'fit [ms]':>9s}"
    )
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


TABLES = {
    "single-view": single_view_table,
    "scale": scale_table,
    "union": union_table,
    "region": region_table,
    "recovery": recovery_table,
}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument(
        "--tables", nargs="+", choices=TABLES, default=["single-view", "scale", "union", "region"]
    )
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--shapes", nargs="+", help="recovery: names of the shapes to run (default: all)")
    parser.add_argument(
        "--noise", nargs="+", type=float, default=[1.0, 2.0, 5.0], help="recovery: noise std [mm]"
    )
    parser.add_argument(
        "--repeats", type=int, default=1, help="recovery: time every fit this many times and keep the fastest"
    )
    parser.add_argument(
        "--ems",
        type=Path,
        help="union: a checkout of EMS (github.com/bmlklwx/EMS-superquadric_fitting) to run beside",
    )
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats must be at least 1, got {args.repeats}")
    load_kernels()
    for name in args.tables:
        print(f"\n== {name} ==")
        TABLES[name](args)


if __name__ == "__main__":
    main()
