"""The relation registry: the one place each of the twelve unsafe spatial relations is defined.

Each ``Relation`` gives its meaning (the text the LLM prompts show), its prompt group, the
frame its region is built in and one *rule* that both region builders interpret: the exact
box of a primitive part (``world.relation_regions``) and the closed-form region of a fitted
superquadric envelope (``world.envelope_regions``). A rule acts on the part's (or envelope's)
bounds [lo, hi] in the frame along ``axis``:

========  =======================================================================  =========
rule      region                                                                   parameter
========  =======================================================================  =========
extrude   the part swept along ``axis`` (side +1 up to, -1 down to) the bound      z_top /
          ``parameter`` (the paper's extrusion of the cloud to the workspace top)  z_bottom
slab      a slab beyond the part's face on ``side`` of ``axis``, ``parameter``     a depth
          deep (along z it stops at z_bottom: empty for a part on the table)
grow      the part grown by ``parameter`` along ``axes`` (0 for ``inside``: the    a margin
          part's own volume); round parts keep their own shape
========  =======================================================================  =========

Frames: ``base`` is the robot base frame (x forward, z up); ``yaw`` is the base frame turned
about z by the part's heading; ``own`` is the part's full rotation (``frame_rotation``).
``test_relation_registry_is_complete`` checks every
relation has every field and that both builders give it a region.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semsafe.exceptions import InvalidInputError, UnknownNameError

MIN_REGION_THICKNESS = 1e-3
"""[m] A region thinner than this along any axis is empty (e.g. ``under`` a part on the table)."""


@dataclass(frozen=True)
class Relation:
    """One unsafe spatial relation of the held object to a scene object (module doc)."""

    name: str
    meaning: str
    group: str
    frame: str
    rule: str
    parameter: str | None
    axes: tuple[int, ...] = (2,)
    side: int = 1


_RELATION_LIST = (
    Relation("above", "the column over the object, up to the workspace top", "vertical", "yaw", "extrude",
             "z_top", (2,), +1),
    Relation("below", "the column under the object, down to the workspace bottom", "vertical", "yaw",
             "extrude", "z_bottom", (2,), -1),
    Relation("on", "a thin slab resting on the object's top surface", "vertical", "yaw", "slab",
             "on_height", (2,), +1),
    Relation("under", "a thin slab just beneath the object's underside", "vertical", "yaw", "slab",
             "under_height", (2,), -1),
    Relation("inside", "the object's own enclosed volume (a microwave's cavity, a box, a sink)",
             "proximity", "own", "grow", None, (0, 1, 2)),
    Relation("around", "a close bubble around the object in every direction", "proximity", "own", "grow",
             "around_margin", (0, 1, 2)),
    Relation("near", "a wider bubble around the object in every direction", "proximity", "own", "grow",
             "near_margin", (0, 1, 2)),
    Relation("beside", "a ring around the object's sides at its own height", "proximity", "yaw", "grow",
             "beside_margin", (0, 1)),
    Relation("in_front_of", "the region between the object and the robot base", "directional", "base",
             "slab", "directional_depth", (0,), -1),
    Relation("behind", "the region on the far side of the object from the robot base", "directional",
             "base", "slab", "directional_depth", (0,), +1),
    Relation("left_of", "the region on the robot's left of the object", "directional", "base", "slab",
             "directional_depth", (1,), +1),
    Relation("right_of", "the region on the robot's right of the object", "directional", "base", "slab",
             "directional_depth", (1,), -1),
)  # fmt: skip

REGISTRY: dict[str, Relation] = {r.name: r for r in _RELATION_LIST}
RELATIONS: tuple[str, ...] = tuple(REGISTRY)
RELATION_GROUPS: dict[str, tuple[str, ...]] = {
    g: tuple(r.name for r in _RELATION_LIST if r.group == g) for g in ("vertical", "proximity", "directional")
}
"""Multi-prompt asks one request per scene object and group."""


def frame_rotation(rotation: np.ndarray, frame: str) -> np.ndarray:
    """The rotation (3, 3) of a relation's ``frame`` for a part of ``rotation`` (module doc): the
    base frame, the part's own, or the base frame turned about z by the heading of the part's
    first axis (its second when the first is near vertical)."""
    if frame == "base":
        return np.eye(3)
    if frame == "own":
        return rotation
    axis = rotation[:, 0] if abs(rotation[2, 0]) < 0.9 else rotation[:, 1]
    yaw = np.arctan2(axis[1], axis[0])
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def relation(name: str) -> Relation:
    """The registry entry of ``name``; an unknown name raises ``UnknownNameError``."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise UnknownNameError("relation", name, RELATIONS) from None


@dataclass(frozen=True)
class RelationParameters:
    """Workspace bounds and sizes [m] of the relation regions (the rules' parameters)."""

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
        if not (np.isfinite(self.z_top) and np.isfinite(self.z_bottom) and self.z_top > self.z_bottom):
            raise InvalidInputError(f"z_top ({self.z_top}) must exceed z_bottom ({self.z_bottom})")

    def value(self, rel: Relation) -> float:
        """The rule parameter [m] of ``rel`` (0 for ``inside``)."""
        return 0.0 if rel.parameter is None else float(getattr(self, rel.parameter))

    def slab_bounds(self, rel: Relation, lo: float, hi: float) -> tuple[float, float]:
        """The (start, end) along the axis of a ``slab`` or ``extrude`` rule for bounds lo, hi."""
        v = self.value(rel)
        if rel.rule == "extrude":
            return (lo, max(v, hi)) if rel.side > 0 else (min(v, lo), hi)
        if rel.side > 0:
            return hi, hi + v
        start = lo - v
        if rel.axes == (2,):
            start = max(start, self.z_bottom)
        return start, lo
