"""Forbidden regions of primitive parts: the registry's rules (``world.relations``) on boxes.

A rule takes the 8 corners of the part's bounding box, expresses them in the relation's
frame, takes their axis-aligned bounds ``[lo, hi]`` there and extrudes, slabs or grows them
as the rule says, giving a box. ``grow`` rules on a sphere or a cylinder (``inside``,
``around``, ``near``) keep the part's own shape, grown by the margin: its bounding box would
depend on a turn about its axis that nothing observes, and a region recovered from its points
could not know that turn. The region is the exact ground truth; the filter encloses it in a
superquadric grown by the robot sphere's radius and the discrete-time margin
(``Primitive.envelope``).
"""

from __future__ import annotations

import numpy as np

from semsafe.geometry.shapes.primitives import Primitive
from semsafe.world.relations import (
    MIN_REGION_THICKNESS,
    Relation,
    RelationParameters,
    frame_rotation,
    relation,
)


def relation_region(
    part: Primitive, relation_name: str, params: RelationParameters | None = None
) -> Primitive | None:
    """The forbidden region for ``relation_name`` to ``part`` (module doc), or None when empty."""
    rel = relation(relation_name)
    p = params or RelationParameters()
    if rel.rule == "grow" and rel.axes == (0, 1, 2) and part.shape != "box":
        return _grown_round_part(part, p.value(rel))
    rot = frame_rotation(part.rotation, rel.frame)
    local = part.corners_world() @ rot
    lo, hi = local.min(axis=0), local.max(axis=0)
    _apply_rule(rel, p, lo, hi)
    extents = hi - lo
    if np.any(extents < MIN_REGION_THICKNESS):
        return None
    return Primitive("box", tuple(extents), rot @ ((lo + hi) / 2.0), rot)


def _apply_rule(rel: Relation, p: RelationParameters, lo: np.ndarray, hi: np.ndarray) -> None:
    """Turn the part's bounds ``lo``, ``hi`` (3,) into the region's, in place."""
    if rel.rule == "grow":
        for axis in rel.axes:
            lo[axis] -= p.value(rel)
            hi[axis] += p.value(rel)
        return
    (axis,) = rel.axes
    lo[axis], hi[axis] = p.slab_bounds(rel, lo[axis], hi[axis])


def _grown_round_part(part: Primitive, grow: float) -> Primitive:
    """A sphere or cylinder grown by ``grow`` [m] in every direction, in its own shape."""
    if part.shape == "sphere":
        return Primitive("sphere", (part.size[0] + grow,), part.position, part.rotation)
    radius, height = part.size
    return Primitive("cylinder", (radius + grow, height + 2.0 * grow), part.position, part.rotation)


def relation_regions(
    parts: list[Primitive],
    relation_name: str,
    params: RelationParameters | None = None,
    cavity: Primitive | None = None,
) -> list[Primitive]:
    """Union of the regions of every part of an object (empty regions left out).

    ``inside`` a container with a ``cavity`` (its enclosed empty volume, a box) is the cavity
    and its walls: a metal cup inside a microwave is in the cavity, not in a wall.
    """
    regions = (relation_region(part, relation_name, params) for part in parts)
    if relation_name == "inside" and cavity is not None:
        regions = (cavity, *regions)
    return [r for r in regions if r is not None]
