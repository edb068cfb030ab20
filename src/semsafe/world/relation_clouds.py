"""The twelve relations on point clouds: extrude the cloud as the registry's rule says, then fit.

The rules and parameters are those of the registry (``semsafe.world.relations``); here each
rule acts on the points instead of a primitive's corners, as the paper does for ``above``
(duplicate the cloud with z at the workspace top), and every shift is taken in the robot base
frame (a cloud has no heading of its own):

- ``extrude``: every point swept along the axis to the bound (``above``: up to z_top);
- ``slab``: the points moved onto the face on the rule's side and swept ``parameter`` beyond;
- ``grow``: the cloud plus copies shifted by offsets in [-margin, margin] along the axes (a
  sampled Minkowski sum with a box); ``inside`` is the cloud itself.

Sweeps and shifts take ``SWEEP_COPIES`` seeded copies per point, so the cloud fills the region.

``region_cloud`` returns None for an empty region (``under`` a cloud resting on the table).
``fit_relation`` fits the union of superquadrics to the extruded cloud.
"""

from __future__ import annotations

import numpy as np

from semsafe.geometry.fitting.single_fit import sparse_outliers
from semsafe.geometry.fitting.union_fit import UnionFit, fit_union
from semsafe.world.relations import MIN_REGION_THICKNESS, RelationParameters, relation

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
    points: np.ndarray, relation_name: str, params: RelationParameters | None = None, seed: int = 0
) -> np.ndarray | None:
    """The extruded cloud (M, 3) [m] of ``relation_name`` to the object sampled by ``points``."""
    rel = relation(relation_name)
    p = params or RelationParameters()
    pts = np.asarray(points, dtype=float)
    pts = pts[~sparse_outliers(pts)]  # an isolated outlier must not stretch the extrusion
    rng = np.random.default_rng(seed)
    if rel.rule == "grow":
        return pts if rel.parameter is None else _shifted(pts, p.value(rel), rel.axes, rng)
    (axis,) = rel.axes
    lo, hi = pts[:, axis].min(), pts[:, axis].max()
    start, end = p.slab_bounds(rel, lo, hi)
    if rel.rule == "extrude":
        return _layers(pts, axis, end if rel.side > 0 else start, pts[:, axis], rng)
    if end - start < MIN_REGION_THICKNESS:
        return None
    return _layers(pts, axis, end, start, rng) if rel.side > 0 else _layers(pts, axis, start, end, rng)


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
