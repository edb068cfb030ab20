"""Declared speed bounds: how fast a moving object or a person is trusted to move.

A filter certifies against a moving object only within its bound (``barriers.moving_envelope``):
the guarantee holds while the object moves no faster. The defaults:

* ``people`` 2.0 m/s: ISO 13855's approach speed of a hand or arm (K = 2000 mm/s, for
  separation distances up to 0.5 m), used for every body part (a map object whose label is a
  person or part of one, ``GuardedObject.alive``);
* ``objects`` 0.5 m/s: an object slid, lifted or carried by a person on a table (a brisk
  hand movement; an object thrown is outside every bound);
* ``at_rest`` 0.2 m/s: how fast an object the map has seen at rest may start to move before a
  view shows it moving (a hand sliding it across the table). It only grows the object's
  envelopes for the time until the next update, with rows of the static kind
  (``live_filter``): an object at rest asks the robot to keep out of that reach, never to
  retreat ahead of it. An object set moving faster from rest is outside the guarantee until
  the next view (at most ``map_period`` plus the map's latency); 0 trusts an object at rest
  to stay put.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from semsafe.exceptions import InvalidInputError


@dataclass(frozen=True)
class SpeedBounds:
    """Speed bounds [m/s] per kind of thing (module doc)."""

    people: float = 2.0
    objects: float = 0.5
    at_rest: float = 0.2

    def __post_init__(self) -> None:
        for name in ("people", "objects", "at_rest"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise InvalidInputError(f"speed bound {name} must be finite and non-negative, got {value}")

    def of(self, alive: bool, moving: bool, stale: bool = False) -> float:
        """The bound [m/s] of a person's body part (``alive``) or an object seen ``moving``, and
        0 for one at rest; a ``stale`` map trusts no object to rest (every object gets
        ``objects``)."""
        if alive:
            return self.people
        if moving or stale:
            return max(self.objects, self.at_rest)
        return 0.0
