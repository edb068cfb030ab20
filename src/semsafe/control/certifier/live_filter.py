"""LiveFilter: a SafetyFilter that follows a live map, swapping its rows between two steps.

A map update (``update(map, captured_at)``) is the world as a view captured at ``captured_at``
[s] saw it; it is swapped in at the start of the next step, never within one. At the swap at
time t, an object with speed bound v_bar (``speed_bounds``: people always, objects the map saw
moving, every object once the map is stale) gets envelopes and regions grown by

    delta = v_bar (t - captured_at + horizon),   horizon = map_period + dt,

what it can move from the view until the next update is due plus one control period, and rows
of the moving kind (``barriers.moving_envelope``), whose h_t = -v_bar ||d|| keeps the robot
ahead of the growth.

The guarantee: every point of an object moving no faster than its bound lies inside its grown
envelope until ``covered_until`` = t + horizon, so a robot outside it there touches nothing. An
object at rest in the map is trusted to stay at rest until a view shows it moving (its bound
``at_rest``, 0 by default).

No update in time: when the clock passes ``covered_until`` the filter regrows the same map's
envelopes for another horizon from its (older) view, and past ``stale_after`` it reports
``stale_map`` and grows every envelope at the objects' bound; when nothing certifies, it
stops (u = 0). A stale map constrains more, never less.
"""

from __future__ import annotations

import threading
import time

import numpy as np

from semsafe.control.barriers.constraint_builder import EnvelopeCache
from semsafe.control.certifier.filter_result import FilterResult, FilterStatus
from semsafe.control.certifier.map_filter import FilterSettings, constraints_from_map, filter_from_map
from semsafe.control.certifier.safety_filter import SafetyFilter
from semsafe.exceptions import InvalidInputError
from semsafe.robots.fr3 import fr3_spec
from semsafe.robots.kinematics import Kinematics, kinematics_holding
from semsafe.robots.spec import RobotSpec
from semsafe.world.safety_map import SafetyMap


class LiveFilter:
    """The filter of a live map (module doc).

    Args:
        safety_map: The first map, seen at ``captured_at`` [s] (the loop's clock).
        robot, mode, rate_hz, settings, kinematics: As ``map_filter.filter_from_map``.
        now: The clock [s] when the filter starts.
    """

    def __init__(
        self,
        safety_map: SafetyMap,
        robot: RobotSpec | None = None,
        mode: str = "semantic",
        rate_hz: float = 45.0,
        settings: FilterSettings | None = None,
        kinematics: tuple[Kinematics, list[int]] | None = None,
        captured_at: float = 0.0,
        now: float = 0.0,
    ) -> None:
        self.settings = settings or FilterSettings()
        if mode == "none":
            raise InvalidInputError("a live filter needs a mode with a filter (geometric or semantic)")
        held = safety_map.held
        self.kinematics = kinematics or kinematics_holding(
            robot or fr3_spec(), held.shape if held else None, held.size if held else ()
        )
        self.map, self.captured_at = safety_map, float(captured_at)
        self.semantic = mode == "semantic" and held is not None
        self.horizon = self.settings.map_period + (self.settings.max_period or 1.0 / rate_hz)
        """[s] How long past a swap its grown envelopes hold a moving object (module doc)."""
        motion = self._motion(safety_map, captured_at, now)
        self.filter: SafetyFilter = filter_from_map(
            safety_map, robot, mode, rate_hz, self.settings, self.kinematics, motion
        )
        self.covered_until = now + self.horizon
        self.envelopes = EnvelopeCache()
        """The envelopes of parts that did not change, kept between swaps."""
        self._pending: tuple[SafetyMap, float] | None = None
        self._lock = threading.Lock()
        self.swaps = 0
        """Map updates swapped in so far."""
        self.swap_seconds: list[float] = []
        """Compute time [s] of each swap (rows built and installed)."""

    @property
    def barrier_names(self) -> tuple[str, ...]:
        """The rows' names of the map in use."""
        return self.filter.barrier_names

    def age(self, now: float) -> float:
        """How old [s] the view of the map in use is at ``now``."""
        return now - self.captured_at

    def update(self, safety_map: SafetyMap, captured_at: float) -> None:
        """Queue a map seen at ``captured_at`` [s]; the next step swaps it in (thread-safe: a
        perception thread may call it while the loop steps). An older view than the one in use
        is ignored."""
        with self._lock:
            if captured_at >= self.captured_at:
                self._pending = (safety_map, float(captured_at))

    def step(self, q: np.ndarray, u_cmd: np.ndarray, now: float) -> FilterResult:
        """The certified command at the clock's ``now`` [s] (``SafetyFilter.step``), after
        swapping in a queued map or regrowing an old one (module doc)."""
        with self._lock:
            pending, self._pending = self._pending, None
        if pending is not None:
            self._install(*pending, now)
        elif now > self.covered_until:
            self._install(self.map, self.captured_at, now)
        result = self.filter.step(q, u_cmd)
        age = self.age(now)
        if age > self.settings.stale_after and result.status is FilterStatus.OK:
            result.status = FilterStatus.STALE_MAP
            result.detail = f"map {age:.2f} s old: every envelope grows at the objects' speed bound"
        return result

    def _motion(self, safety_map: SafetyMap, captured_at: float, now: float) -> dict:
        """{object: (speed bound, growth)} of every object with a bound > 0 (module doc)."""
        reach = now - captured_at + self.horizon
        stale = now - captured_at > self.settings.stale_after
        bounds = self.settings.speed_bounds
        motion = {}
        for o in safety_map.objects:
            speed = bounds.of(o.alive, o.moving, stale)
            if speed > 0.0:
                motion[o.name] = (speed, speed * reach)
        return motion

    def _install(self, safety_map: SafetyMap, captured_at: float, now: float) -> None:
        started = time.perf_counter()
        motion = self._motion(safety_map, captured_at, now)
        rows = constraints_from_map(
            safety_map, self.kinematics, self.semantic, self.settings, motion, self.envelopes
        )
        self.filter.swap(rows)
        self.map, self.captured_at = safety_map, captured_at
        self.covered_until = now + self.horizon
        self.swaps += 1
        self.swap_seconds.append(time.perf_counter() - started)
