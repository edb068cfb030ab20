"""The twelve unsafe spatial relations as forbidden regions: the one place their rules live.

Every rule turns one object part into one region (a union over parts for the object). A rule
takes the 8 corners of the part's bounding box, expresses them in a *frame*, takes their
axis-aligned bounds ``[lo, hi]`` there and then extends or grows those bounds, giving a box;
``inside``, ``around`` and ``near`` of a sphere or a cylinder keep the part's own shape, grown
by the margin (its bounding box would depend on a turn about its axis that nothing observes,
and a region recovered from its points could not know that turn):

============  ======  ==============================================================
relation      frame   region (bounds in the frame; parameters in ``RelationParameters``)
============  ======  ==============================================================
above         yaw     footprint; z from the part's bottom up to ``z_top`` (the paper's
                      extrusion of the cloud to the workspace top)
below         yaw     footprint; z from ``z_bottom`` up to the part's top
on            yaw     footprint; z from the part's top to top + ``on_height``
under         yaw     footprint; z from bottom - ``under_height`` (not below ``z_bottom``)
                      to the part's bottom (empty for parts resting on the table)
inside        own     the part's own volume (its enclosed cavity and walls)
around        own     the part grown by ``around_margin`` in every direction
near          own     the part grown by ``near_margin`` in every direction
beside        yaw     the part grown by ``beside_margin`` in x and y, at its own height
in_front_of   base    x from lo - ``directional_depth`` to lo (toward the robot base)
behind        base    x from hi to hi + ``directional_depth``
left_of       base    y from hi to hi + ``directional_depth`` (+y, the robot's left)
right_of      base    y from lo - ``directional_depth`` to lo (-y)
============  ======  ==============================================================

Frames: ``base`` is the robot base frame (x forward, z up); ``yaw`` is the base frame turned
about z by the part's heading (its local x axis projected on the table); ``own`` is the part's
full rotation. The region is the exact ground truth; the filter encloses it in a superquadric
grown by the robot sphere's radius and the discrete-time margin (``Primitive.envelope``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semsafe.exceptions import InvalidInputError, UnknownNameError
from semsafe.geometry.primitives import Primitive

RELATIONS = (
    "above",
    "below",
    "on",
    "under",
    "inside",
    "around",
    "near",
    "beside",
    "in_front_of",
    "behind",
    "left_of",
    "right_of",
)
_FRAMES = {
    "above": "yaw",
    "below": "yaw",
    "on": "yaw",
    "under": "yaw",
    "inside": "own",
    "around": "own",
    "near": "own",
    "beside": "yaw",
    "in_front_of": "base",
    "behind": "base",
    "left_of": "base",
    "right_of": "base",
}
MIN_REGION_THICKNESS = 1e-3
"""[m] A region thinner than this along any axis is empty (e.g. ``under`` a part on the table)."""


@dataclass(frozen=True)
class RelationParameters:
    """Workspace bounds and sizes [m] of the relation regions."""

    z_top: float = 1.2
    z_bottom: float = 0.0
    on_height: float = 0.10
    under_height: float = 0.10
    around_margin: float = 0.10
    near_margin: float = 0.25
    beside_margin: float = 0.15
    directional_depth: float = 0.30

    def __post_init__(self) -> None:
        for name in (
            "on_height",
            "under_height",
            "around_margin",
            "near_margin",
            "beside_margin",
            "directional_depth",
        ):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise InvalidInputError(f"{name} must be positive and finite, got {value}")
        if not self.z_top > self.z_bottom:
            raise InvalidInputError(f"z_top ({self.z_top}) must exceed z_bottom ({self.z_bottom})")


def _frame_rotation(part: Primitive, frame: str) -> np.ndarray:
    if frame == "base":
        return np.eye(3)
    if frame == "own":
        return part.rotation
    axis = part.rotation[:, 0] if abs(part.rotation[2, 0]) < 0.9 else part.rotation[:, 1]
    yaw = np.arctan2(axis[1], axis[0])
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def relation_region(
    part: Primitive, relation: str, params: RelationParameters | None = None
) -> Primitive | None:
    """The forbidden region for ``relation`` to ``part`` (module doc), or None when it is empty."""
    if relation not in _FRAMES:
        raise UnknownNameError("relation", relation, RELATIONS)
    p = params or RelationParameters()
    grow = _growth(relation, p)
    if grow is not None and part.shape != "box":
        return _grown_round_part(part, grow)
    rot = _frame_rotation(part, _FRAMES[relation])
    local = part.corners_world() @ rot
    lo, hi = local.min(axis=0), local.max(axis=0)
    if grow is not None:
        lo, hi = lo - grow, hi + grow
    elif relation == "beside":
        lo[:2] -= p.beside_margin
        hi[:2] += p.beside_margin
    elif relation == "above":
        hi[2] = max(p.z_top, hi[2])
    elif relation == "below":
        lo[2] = min(p.z_bottom, lo[2])
    elif relation == "on":
        lo[2], hi[2] = hi[2], hi[2] + p.on_height
    elif relation == "under":
        lo[2], hi[2] = max(lo[2] - p.under_height, p.z_bottom), lo[2]
    else:
        axis = 0 if relation in ("in_front_of", "behind") else 1
        if relation in ("in_front_of", "right_of"):
            lo[axis], hi[axis] = lo[axis] - p.directional_depth, lo[axis]
        else:
            lo[axis], hi[axis] = hi[axis], hi[axis] + p.directional_depth
    extents = hi - lo
    if np.any(extents < MIN_REGION_THICKNESS):
        return None
    return Primitive("box", tuple(extents), rot @ ((lo + hi) / 2.0), rot)


def _growth(relation: str, p: RelationParameters) -> float | None:
    """The margin [m] by which the part itself grows into the region of ``inside``, ``around``
    or ``near``; None for the other relations."""
    return {"inside": 0.0, "around": p.around_margin, "near": p.near_margin}.get(relation)


def _grown_round_part(part: Primitive, grow: float) -> Primitive:
    """A sphere or cylinder grown by ``grow`` [m] in every direction, in its own shape: its
    bounding box would depend on a turn about its axis that nothing observes."""
    if part.shape == "sphere":
        return Primitive("sphere", (part.size[0] + grow,), part.position, part.rotation)
    radius, height = part.size
    return Primitive("cylinder", (radius + grow, height + 2.0 * grow), part.position, part.rotation)


def relation_regions(
    parts: list[Primitive], relation: str, params: RelationParameters | None = None
) -> list[Primitive]:
    """Union of the regions of every part of an object (empty regions left out)."""
    regions = (relation_region(part, relation, params) for part in parts)
    return [r for r in regions if r is not None]
