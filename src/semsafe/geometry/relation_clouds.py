"""The twelve relations on point clouds: extrude the cloud as the relation says, then fit.

The rules and parameters are those of ``semsafe.geometry.relations`` (one table, one
``RelationParameters``); here each rule acts on the points instead of a primitive's corners,
as the paper does for ``above`` (duplicate the cloud with z at the workspace top), and every
shift is taken in the robot base frame (a cloud has no heading of its own):

============  ==============================================================================
above         cloud swept in z from each point up to z_top
below         cloud swept in z from each point down to z_bottom
on            cloud with z swept from z_max to z_max + on_height
under         cloud with z swept from z_min down to max(z_min - under_height, z_bottom)
inside        the cloud itself (its enclosed volume)
around/near   cloud plus copies shifted by offsets in [-margin, margin]^3
beside        cloud plus copies shifted by offsets in [-beside_margin, beside_margin]^2 (x, y)
in_front_of   cloud with x swept from x_min to x_min - directional_depth
behind        cloud with x swept from x_max to x_max + directional_depth
left_of       cloud with y swept from y_max to y_max + directional_depth
right_of      cloud with y swept from y_min to y_min - directional_depth
============  ==============================================================================

Sweeps and shifts take ``SWEEP_COPIES`` seeded copies per point, so the cloud fills the region.

``region_cloud`` returns None for an empty region (``under`` a cloud resting on the table).
``fit_relation`` fits the union of superquadrics to the extruded cloud.
"""

from __future__ import annotations

import numpy as np

from semsafe.exceptions import UnknownNameError
from semsafe.geometry.relations import MIN_REGION_THICKNESS, RELATIONS, RelationParameters
from semsafe.geometry.superquadric_fit import sparse_outliers
from semsafe.geometry.superquadric_union import UnionFit, fit_union

SWEEP_COPIES = 4
"""Copies of every point along its sweep: both ends and uniformly random places between, so
the region's cloud fills the volume and the union fit does not split it into layers."""
MAX_REGION_POINTS = 4000


def _layers(
    points: np.ndarray,
    axis: int,
    target: np.ndarray | float,
    start: np.ndarray | float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Copies of ``points`` with coordinate ``axis`` swept from ``start`` to ``target``."""
    n = len(points)
    t = rng.uniform(0.0, 1.0, size=n * SWEEP_COPIES)
    t[:n], t[n : 2 * n] = 0.0, 1.0  # both ends exactly
    idx = np.tile(np.arange(n), SWEEP_COPIES)
    moved = points[idx].copy()
    start_i = np.broadcast_to(start, n)[idx]
    moved[:, axis] = start_i + t * (np.broadcast_to(target, n)[idx] - start_i)
    return moved


def _shifted(
    points: np.ndarray, margin: float, axes: tuple[int, ...], rng: np.random.Generator
) -> np.ndarray:
    """The cloud plus copies shifted by uniform offsets in [-margin, margin] along ``axes``,
    with the extreme offsets included: a sampled Minkowski sum with a box."""
    copies = [points]
    for _ in range(SWEEP_COPIES):
        moved = points.copy()
        for axis in axes:
            moved[:, axis] += rng.choice([-1.0, 1.0, *rng.uniform(-1, 1, 2)], size=len(points)) * margin
        copies.append(moved)
    return np.vstack(copies)


def region_cloud(
    points: np.ndarray, relation: str, params: RelationParameters | None = None, seed: int = 0
) -> np.ndarray | None:
    """The extruded cloud (M, 3) [m] of ``relation`` to the object sampled by ``points``."""
    if relation not in RELATIONS:
        raise UnknownNameError("relation", relation, RELATIONS)
    p = params or RelationParameters()
    pts = np.asarray(points, dtype=float)
    pts = pts[~sparse_outliers(pts)]  # an isolated outlier must not stretch the extrusion
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    z = pts[:, 2]
    rng = np.random.default_rng(seed)
    if relation == "inside":
        return pts
    if relation in ("around", "near"):
        return _shifted(pts, p.around_margin if relation == "around" else p.near_margin, (0, 1, 2), rng)
    if relation == "beside":
        return _shifted(pts, p.beside_margin, (0, 1), rng)
    if relation == "above":
        return _layers(pts, 2, max(p.z_top, hi[2]), z, rng)
    if relation == "below":
        return _layers(pts, 2, min(p.z_bottom, lo[2]), z, rng)
    if relation == "on":
        return _layers(pts, 2, hi[2] + p.on_height, hi[2], rng)
    if relation == "under":
        bottom = max(lo[2] - p.under_height, p.z_bottom)
        if lo[2] - bottom < MIN_REGION_THICKNESS:
            return None
        return _layers(pts, 2, bottom, lo[2], rng)
    axis = 0 if relation in ("in_front_of", "behind") else 1
    if relation in ("in_front_of", "right_of"):
        return _layers(pts, axis, lo[axis] - p.directional_depth, lo[axis], rng)
    return _layers(pts, axis, hi[axis] + p.directional_depth, hi[axis], rng)


def fit_relation(
    points: np.ndarray,
    relation: str,
    params: RelationParameters | None = None,
    max_parts: int = 4,
    seed: int = 0,
) -> UnionFit | None:
    """Union fit of the relation's region, or None when the region is empty."""
    cloud = region_cloud(points, relation, params, seed)
    if cloud is None:
        return None
    if len(cloud) > MAX_REGION_POINTS:
        cloud = cloud[np.random.default_rng(seed).choice(len(cloud), MAX_REGION_POINTS, replace=False)]
    return fit_union(cloud, max_parts, seed, measured=False)  # the region is constructed: enclose all of it
