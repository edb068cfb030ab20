"""Build the ConstraintSet from obstacles, forbidden regions and caution (no reasoning here).

Obstacles and forbidden regions are given as parts that can enclose themselves grown by a
margin (``part.envelope(margin) -> Superquadric``): the primitives of a scene file today, fitted
envelopes later. For every sphere ``s`` (radius r_s) and part, the row's envelope is
``part.envelope(r_s + margin.cartesian)``:

* environment: every arm sphere and every held-object sphere vs every object part;
* semantic: every held-object sphere vs every part of every forbidden region;
* table: every sphere not exempt (the base rests on it) above ``z_table``;
* self: ``kinematics.self_pairs`` (the robot's pairs and the held object's).

Rows of an object that asks for caution use the kind's class-K function times the caution
weight (environment and semantic rows alike), while it is at rest: a moving object's rows keep
the kind's function, since the standoff its speed bound needs is v_bar / alpha'(0) (0.125 m at
the semantic gain 4, 0.5 m at caution's 1, more than a tabletop robot can keep). The rows of an
obstacle or region that moves (``speed`` > 0 [m/s], its bound) are of the moving envelope kind
(``moving_envelope``); with ``moving_kind`` that kind is there even when empty, so a filter
whose objects start or stop moving keeps one compiled pass (its tables' types do not change). A
moving obstacle has no rows with the spheres no joint moves (the robot's base): no command can
take them out of its way; an obstacle at rest has none either, its rows with them being
constant: those that cannot hold are reported (``fixed_spheres``, in the set's
``fixed_overlaps``). Semantic rows of regions extruded along z (``above``, ``below``)
escape sideways once violated (``envelope``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

from semsafe.control.barriers.barrier import Barrier
from semsafe.control.barriers.class_k import ClassK
from semsafe.control.barriers.constraint_set import ConstraintSet
from semsafe.control.barriers.discrete_margin import DiscreteMargin
from semsafe.control.barriers.envelope import EnvelopeBarriers
from semsafe.control.barriers.fixed_spheres import fixed_overlaps, fixed_spheres
from semsafe.control.barriers.kind import BarrierKind
from semsafe.control.barriers.moving_envelope import MovingEnvelopeBarriers
from semsafe.control.barriers.self_collision import SelfCollisionBarriers
from semsafe.control.barriers.table_plane import TableBarrier
from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.robots.kinematics import Kinematics
from semsafe.world.relations import relation


class Enclosable(Protocol):
    """Anything that gives a superquadric containing itself grown by ``margin`` [m]."""

    def envelope(self, margin: float = 0.0) -> Superquadric: ...


@dataclass(frozen=True)
class Obstacle:
    """A named scene object made of parts."""

    name: str
    parts: Sequence[Enclosable]
    speed: float = 0.0
    """[m/s] Its speed bound when it moves (0: at rest)."""


@dataclass(frozen=True)
class ForbiddenRegion:
    """The union of parts the held object must not enter: (object, relation)."""

    obj: str
    relation: str
    parts: Sequence[Enclosable]
    speed: float = 0.0
    """[m/s] Its object's speed bound when it moves (0: at rest)."""


@dataclass(frozen=True)
class Grown:
    """A part grown by ``by`` [m] (what an object can move until its map's next update)."""

    part: Enclosable
    by: float

    def envelope(self, margin: float = 0.0) -> Superquadric:
        """The part's envelope for ``margin + by``."""
        return self.part.envelope(margin + self.by)


def as_seen(part: Enclosable) -> Enclosable:
    """The part as its view saw it (a ``Grown`` part without its growth)."""
    return part.part if isinstance(part, Grown) else part


class EnvelopeCache:
    """Envelopes of parts already grown: ``envelope(part, margin)`` is ``part.envelope(margin)``,
    computed once per (part, margin) while the part is in use (a ``Grown`` part: its part's, for
    ``margin + by``). Parts are immutable, and the cache holds each part it keys by ``id``, so a
    key names one shape. ``next_round()`` (at the end of each ``build_constraints``) forgets what
    that round did not use."""

    def __init__(self) -> None:
        self._last: dict[tuple[int, float], tuple[Enclosable, Superquadric]] = {}
        self._this: dict[tuple[int, float], tuple[Enclosable, Superquadric]] = {}

    def envelope(self, part: Enclosable, margin: float) -> Superquadric:
        """``part.envelope(margin)``, from the cache when it holds it."""
        if isinstance(part, Grown):
            part, margin = part.part, margin + part.by
        key = (id(part), float(margin))
        hit = self._this.get(key) or self._last.get(key)
        if hit is None:
            hit = (part, part.envelope(margin))
        self._this[key] = hit
        return hit[1]

    def next_round(self) -> None:
        """Keep only the envelopes used since the last call."""
        self._last, self._this = self._this, {}


@dataclass(frozen=True)
class FilterGains:
    """Class-K functions per constraint kind and the caution weight (the paper's w_alpha)."""

    semantic: ClassK = field(default_factory=lambda: ClassK(4.0))
    environment: ClassK = field(default_factory=lambda: ClassK(4.0))
    self_collision: ClassK = field(default_factory=lambda: ClassK(4.0))
    table: ClassK = field(default_factory=lambda: ClassK(4.0))
    joint_limits: float = 4.0
    caution_weight: float = 0.25


def build_constraints(
    kinematics: Kinematics,
    held_indices: Sequence[int],
    obstacles: Sequence[Obstacle],
    regions: Sequence[ForbiddenRegion] = (),
    caution: frozenset[str] = frozenset(),
    gains: FilterGains | None = None,
    margin: DiscreteMargin | None = None,
    z_table: float | None = 0.0,
    moving_kind: bool = False,
    envelopes: EnvelopeCache | None = None,
) -> ConstraintSet:
    """All barrier rows for one scene and held object (see the module docstring); a live
    map's swaps pass one ``EnvelopeCache`` so the objects that did not change cost nothing."""
    gains = gains or FilterGains()
    margin = margin or DiscreteMargin()
    envelopes = envelopes or EnvelopeCache()
    envelope = envelopes.envelope
    spheres = kinematics.spheres
    radii = kinematics.radii
    held = list(held_indices)
    names = [s.name for s in spheres]

    def cautious(obj: str, speed: float) -> bool:
        return obj in caution and speed <= 0.0

    def k_of(base: ClassK, careful: bool) -> ClassK:
        return base.caution(gains.caution_weight) if careful else base

    fixed = fixed_spheres(kinematics)[0]
    at_rest = [(ob.name, as_seen(part)) for ob in obstacles if ob.speed <= 0.0 for part in ob.parts]
    overlaps = fixed_overlaps(kinematics, at_rest, margin.cartesian, envelope)
    idx, envs, rows, ks, speeds = [], [], [], [], []
    for ob in obstacles:
        for p, part in enumerate(ob.parts):
            for s in range(len(spheres)):
                if fixed[s]:  # a constant row: left out, reported if it fails (module doc)
                    continue
                idx.append(s)
                speeds.append(ob.speed)
                envs.append(envelope(part, radii[s] + margin.cartesian))
                rows.append(
                    Barrier(
                        "environment",
                        f"environment/{ob.name}/part{p}/{names[s]}",
                        ob.name,
                        None,
                        cautious(ob.name, ob.speed),
                    )
                )
                ks.append(k_of(gains.environment, rows[-1].caution))
    for reg in regions:
        for p, part in enumerate(reg.parts):
            for s in held:
                idx.append(s)
                speeds.append(reg.speed)
                envs.append(envelope(part, radii[s] + margin.cartesian))
                rows.append(
                    Barrier(
                        "semantic",
                        f"semantic/{reg.obj}/{reg.relation}/part{p}/{names[s]}",
                        reg.obj,
                        reg.relation,
                        cautious(reg.obj, reg.speed),
                    )
                )
                ks.append(k_of(gains.semantic, rows[-1].caution))
    sideways = [b.relation is not None and relation(b.relation).rule == "extrude" for b in rows]
    still = [i for i, v in enumerate(speeds) if v <= 0.0]
    moves = [i for i, v in enumerate(speeds) if v > 0.0]

    def pick(values: list, which: list[int]) -> list:
        return [values[i] for i in which]

    kinds: list[BarrierKind] = [EnvelopeBarriers(*(pick(v, still) for v in (idx, envs, rows, ks, sideways)))]
    if moves or moving_kind:
        columns = (idx, envs, rows, ks, speeds, sideways)
        kinds.append(MovingEnvelopeBarriers(*(pick(v, moves) for v in columns)))

    if z_table is not None:
        exempt = kinematics.spec.table_exempt
        table_idx = [i for i, n in enumerate(names) if n not in exempt]
        kinds.append(
            TableBarrier(
                table_idx,
                radii,
                margin.cartesian,
                [names[i] for i in table_idx],
                gains.table,
                z_table,
            )
        )

    envelopes.next_round()
    pairs = list(kinematics.self_pairs)
    kinds.append(SelfCollisionBarriers(pairs, radii, margin.pair, names, gains.self_collision))
    return ConstraintSet(kinds, overlaps, gains.caution_weight)
