"""Rows no joint can change: a sphere on a body no joint moves (the robot's base).

A row between such a sphere and an object at rest is constant: h(q) = h for every q and its
gradient G = 0. If it holds (h >= 0) it holds whatever the command and is left out; if it does
not, no command can make it hold and the map or the scene is wrong there, so it is left out
too, reported once when the filter is built (``FixedOverlap.message``) and everything else is
still certified. (A moving object has no rows with these spheres either: no command takes the
base out of its way; ``constraint_builder``.)
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from semsafe.geometry.shapes.superquadric import Superquadric
from semsafe.robots.kinematics import Kinematics

log = logging.getLogger(__name__)
_reported: set[str] = set()


@dataclass(frozen=True)
class FixedOverlap:
    """An object's envelope (grown by a base sphere's radius and the margin) holding the centre
    of a sphere no joint moves.

    Attributes:
        obj: The object's name.
        sphere: The sphere's name (``link0_s1``).
        body: Its body (``link0``).
        depth: [m] How far inside the grown envelope the centre lies, along the ray from the
            envelope's centre (exact for a sphere).
    """

    obj: str
    sphere: str
    body: str
    depth: float

    def message(self) -> str:
        """The one line a user can act on."""
        return (
            f"the {self.obj}'s envelope overlaps the robot's base ({self.body}) by "
            f"{100 * self.depth:.1f} cm: move the {self.obj} or check its envelope "
            "(those rows are left out; the filter certifies the rest)"
        )


def fixed_spheres(kinematics: Kinematics) -> tuple[np.ndarray, np.ndarray]:
    """(mask (S,) of the spheres no joint moves, their centres (S, 3) [m], valid where masked)."""
    spec = kinematics.spec
    state = kinematics.compute(0.5 * (spec.q_min + spec.q_max))
    return np.abs(state.J_spheres).max(axis=(1, 2)) == 0.0, state.p_spheres


def overlap_depth(envelope: Superquadric, p: np.ndarray) -> float:
    """How far [m] the point ``p`` (3,) lies inside ``envelope`` along the ray from its centre
    (0 outside): L (1 - F), L = ||p - c|| / F the ray's length to the surface, F the gauge."""
    f = float(envelope.gauge(p)[0][0])
    if f >= 1.0:
        return 0.0
    reach = float(np.linalg.norm(p - envelope.center))
    length = reach / f if f > 1e-9 else float(envelope.scale.min())
    return length * (1.0 - f)


def fixed_overlaps(
    kinematics: Kinematics,
    parts: Iterable[tuple[str, object]],
    margin: float,
    envelope: Callable[[object, float], Superquadric] | None = None,
) -> tuple[FixedOverlap, ...]:
    """The deepest overlap per (object, body) of the (object name, part) pairs given (a part:
    anything with ``envelope(margin) -> Superquadric``, ``constraint_builder.Enclosable``), each
    part grown by a fixed sphere's radius plus ``margin`` [m] (``envelope(part, grow)``,
    default ``part.envelope(grow)``), with the spheres no joint moves."""
    fixed, centres = fixed_spheres(kinematics)
    grow = envelope or (lambda part, g: part.envelope(g))
    deepest: dict[tuple[str, str], FixedOverlap] = {}
    for name, part in parts:
        for s in np.flatnonzero(fixed):
            sphere = kinematics.spheres[s]
            depth = overlap_depth(grow(part, float(kinematics.radii[s]) + margin), centres[s])
            key = (name, sphere.body)
            if depth > 0.0 and (key not in deepest or depth > deepest[key].depth):
                deepest[key] = FixedOverlap(name, sphere.name, sphere.body, depth)
    return tuple(deepest.values())


def report(overlaps: tuple[FixedOverlap, ...]) -> None:
    """Log each overlap's message as a warning, once per process (a campaign builds a scene's
    filter for every episode)."""
    for overlap in overlaps:
        line = overlap.message()
        if line not in _reported:
            _reported.add(line)
            log.warning(line)
