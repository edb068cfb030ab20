"""Live map updates in simulation: the maps a perception loop sends the filter during an episode.

A source is captured every ``period`` [s] of simulated time from the simulation's state then
(``capture(sim, t)``) and returns the map that view gives and its latency [s] (what a real loop
would spend; rendering is the camera's, not counted). The rollout delivers
the map to the ``LiveFilter`` that much later (``sim.rollout``).

* ``TruthUpdates``: the scene file where everything is at t (primitives, exact regions): the
  filter's side of a live map with perfect perception, delivered after a declared ``latency``
  (``TRUTH_LATENCY``), not the wall clock's, so a run's figures do not depend on the machine's speed.
* ``perception.map_tracker.MapTracker`` through the scene's fixed cameras
  (``sim.tracked_updates``): what the pixels give.

Both mark what a tracker knows: an object is ``moving`` when it moved (or appeared) within
the last ``MOVING_HOLD`` s before the view, ``alive`` when its label is a person's body part.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Protocol

import numpy as np

from semsafe.exceptions import InvalidInputError
from semsafe.reasoning.object_properties import is_alive
from semsafe.world.safety_map import SafetyMap, safety_map_from_scene
from semsafe.world.scene import Scene

MAP_UPDATES = ("once", "live")
"""When an episode's map is made: once at t = 0, or live during it (``sim.evaluate``)."""

TRUTH_LATENCY = 0.03
"""[s] The latency of a map of the truth: what building it took on a 2-core machine (26-34 ms,
wall clock), fixed so that where an update lands between two filter steps does not depend on the
machine's speed."""

MOVING_HOLD = 1.0
"""[s] How long after it last moved (or appeared) an object is still treated as moving."""


class MapUpdates(Protocol):
    """A live map's source in simulation (module doc)."""

    period: float

    def capture(self, sim, t: float) -> tuple[SafetyMap, float]:
        """(the map seen at time t [s], its latency [s])."""
        ...


def moved_recently(scene: Scene, name: str, t: float, hold: float = MOVING_HOLD) -> bool:
    """Whether object ``name`` moved or appeared within [t - hold, t] (its ground truth)."""
    motion = scene.object(name).motion
    if t - hold < motion.present[0] <= t and motion.present[0] > 0.0:
        return True
    if not motion.moves:
        return False
    poses = motion.poses(np.linspace(max(t - hold, 0.0), t, 11))
    return bool(np.abs(poses[1:] - poses[0]).max() > 1e-9)


class TruthUpdates:
    """The scene's truth at every capture (module doc), every ``period`` [s], each delivered
    ``latency`` [s] after it."""

    def __init__(self, scene: Scene, period: float = 0.1, latency: float = TRUTH_LATENCY) -> None:
        if not (np.isfinite(latency) and latency >= 0.0):
            raise InvalidInputError(f"a map's latency must be finite and >= 0 s, got {latency}")
        self.scene, self.period, self.latency = scene, period, latency

    def capture(self, sim, t: float) -> tuple[SafetyMap, float]:
        truth = safety_map_from_scene(self.scene, t)
        objects = tuple(
            replace(o, alive=is_alive(o.label), moving=moved_recently(self.scene, o.name, t))
            for o in truth.objects
        )
        return replace(truth, objects=objects), self.latency
