"""The volume of a relation's exact region of a superquadric, on a grid: what regions are judged by.

The region is the registry's rule applied to every point of the envelope E (``envelope_regions``
describes it), independently of how a region is built. E is sampled at the centres of cells of
side ``cell`` [m] in the relation's frame, with the rule's axis k last:

- ``extrude``: a column over every occupied cell (x, y), from the lowest occupied cell up to the
  bound (down to it for side -1), so volume = sum over columns of their length x cell^2;
- ``slab``: the projection's area (occupied columns) x the slab's depth;
- ``grow`` horizontally (``beside``): every layer of E along z dilated by the square [-m, m]^2;
- ``grow`` along all axes: E grown in its own shape, whose volume is known in closed form.

The estimate's error is about a cell on every side of the region (cells cut by the boundary).
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import maximum_filter

from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.geometry.shapes.support_function import bounds, support
from semsafe.world.relations import MIN_REGION_THICKNESS, RelationParameters, frame_rotation, relation


def _occupancy(sq: Superquadric, frame: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """(cells (I, J, K) bool inside ``sq``, lower corner (3,) [m] in frame coordinates)."""
    lo, hi = bounds([sq], frame)
    lo, hi = lo - cell, hi + cell
    axes = [np.arange(a + cell / 2, b, cell) for a, b in zip(lo, hi, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    inside = sq.gauge(grid.reshape(-1, 3) @ frame.T)[0] <= 1.0
    return inside.reshape(grid.shape[:3]), lo


def exact_region_volume(
    envelope: Superquadric, relation_name: str, params: RelationParameters | None = None, cell: float = 0.002
) -> float:
    """The volume [m^3] of the exact region of ``relation_name`` to ``envelope`` (module doc);
    0 for an empty region."""
    rel = relation(relation_name)
    p = params or RelationParameters()
    margin = p.value(rel)
    if rel.rule == "grow" and rel.axes == (0, 1, 2):
        grown = Superquadric(envelope.center, envelope.rotation, envelope.scale + margin, envelope.epsilon)
        return grown.volume()
    frame = frame_rotation(envelope.rotation, rel.frame)
    axis = 2 if rel.rule == "grow" else rel.axes[0]
    order = [i for i in range(3) if i != axis] + [axis]
    occupied, corner = _occupancy(envelope, frame[:, order], cell)
    if rel.rule == "grow":
        width = 2 * round(margin / cell) + 1
        padded = np.pad(occupied, ((width, width), (width, width), (0, 0)))
        grown = maximum_filter(padded, size=(width, width, 1))
        return float(grown.sum()) * cell**3
    columns = occupied.any(axis=2)
    lo_z = corner[2] + cell * np.argmax(occupied, axis=2)  # the lowest occupied cell's floor
    hi_z = corner[2] + cell * (occupied.shape[2] - np.argmax(occupied[:, :, ::-1], axis=2))
    k = frame[:, axis]
    start, end = p.slab_bounds(rel, -float(support(envelope, -k)[0]), float(support(envelope, k)[0]))
    if end - start < MIN_REGION_THICKNESS:
        return 0.0
    if rel.rule == "extrude":
        length = end - lo_z if rel.side > 0 else hi_z - start
        return float(np.sum(np.where(columns, length, 0.0))) * cell**2
    return float(columns.sum()) * cell**2 * (end - start)


def union_volume(parts: list[Superquadric], cell: float = 0.002) -> float:
    """The volume [m^3] of the union of ``parts``, counted on a grid of side ``cell`` [m] over
    their bounding box (0 for none)."""
    if not parts:
        return 0.0
    lo, hi = bounds(parts)
    axes = [np.arange(a + cell / 2, b, cell) for a, b in zip(lo, hi, strict=True)]
    total = 0
    for x in axes[0]:  # one slab of cells at a time: a column region has millions of them
        grid = np.stack(np.meshgrid([x], axes[1], axes[2], indexing="ij"), axis=-1).reshape(-1, 3)
        inside = np.zeros(len(grid), dtype=bool)
        for sq in parts:
            inside |= sq.gauge(grid)[0] <= 1.0
        total += int(inside.sum())
    return total * cell**3
