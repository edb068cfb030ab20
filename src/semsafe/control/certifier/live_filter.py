"""LiveFilter: a SafetyFilter that follows a live map, swapping its rows between two steps.

A map update (``update(map, captured_at)``) is the world as a view captured at ``captured_at``
[s] saw it; it is swapped in at the start of the next step, never within one. At the swap at
time t, an object with speed bound v_bar (``speed_bounds``: people always, objects the map saw
moving, every object once the map is stale) gets envelopes and regions grown by

    delta = v_bar (t - captured_at + horizon),   horizon = map_period + dt,

what it can move from the view until the next update is due plus one control period, and rows
of the moving kind (``barriers.moving_envelope``), whose h_t = -v_bar ||d|| keeps the robot
ahead of the growth.

An object the map saw at rest may start to move before a view shows it (a hand slides it): its
envelopes and regions are grown by the start-up speed ``at_rest`` (0.2 m/s by default) times
the same reach, rounded up to the millimetre, with rows of the static kind (h_t = 0: it asks
the robot to keep out of that reach, not to retreat ahead of it). When a view shows it moving,
its growth becomes its moving bound's, from an envelope the robot was already kept out of.

The guarantee: every point of an object moving no faster than its bound (an object at rest:
starting no faster than ``at_rest``) lies inside its grown envelope until ``covered_until`` =
t + horizon, so a robot outside it there touches nothing.

The rows of an update are built by the caller of ``update`` (a perception thread: the build is
part of the map's latency); the loop's step only installs them. When no command keeps ahead of
a moving object's bound (a hand faster than the arm, a box put down where the arm is), the step
is certified against the grown envelopes alone (``moving_envelope.outpaced``: they hold the
object until the next update; from a fresh view, a robot sphere already inside one is led out
of it, not held where it is) and reported ``outpaced``. So is a step whose solver found no
command at all (a solver failure, such as daqp's cycling on a degenerate QP): either way no
certified command keeps ahead.

No update in time: when the clock passes ``covered_until`` the filter regrows the same map's
envelopes for another horizon from its (older) view (in the loop: that step is slower), and
past ``stale_after`` it reports ``stale_map`` and grows every envelope at the objects' bound;
when nothing certifies, it stops (u = 0). A stale map constrains more, never less.

With a ``clock`` (a callable giving the loop's time [s]) ``step(q, u_cmd)`` reads ``now`` from
it, so the filter drops into a ``CertifiedLoop`` like a ``SafetyFilter``.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np

from semsafe.control.barriers.constraint_builder import EnvelopeCache
from semsafe.control.barriers.constraint_set import ConstraintSet
from semsafe.control.barriers.moving_envelope import outpaced
from semsafe.control.certifier.filter_result import FilterResult, FilterStatus
from semsafe.control.certifier.loop_state import LoopState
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
        clock: The loop's clock () -> t [s], for ``step`` without ``now`` (module doc).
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
        clock: Callable[[], float] | None = None,
    ) -> None:
        self.clock = clock
        self.settings = settings or FilterSettings()
        if mode == "none":
            raise InvalidInputError("a live filter needs a mode with a filter (geometric or semantic)")
        held = safety_map.held
        self.kinematics = kinematics or kinematics_holding(
            robot or fr3_spec(), held.shape if held else None, held.size if held else ()
        )
        self.semantic = mode == "semantic" and held is not None
        self.period = self.settings.max_period or 1.0 / rate_hz
        """[s] The longest control period."""
        self.horizon = self.settings.map_period + self.period
        """[s] How long past an update its grown envelopes hold a moving object (module doc)."""
        motion = self._motion(safety_map, captured_at, now)
        self.filter: SafetyFilter = filter_from_map(
            safety_map, robot, mode, rate_hz, self.settings, self.kinematics, motion
        )
        self.fallback: SafetyFilter = filter_from_map(
            safety_map, robot, mode, rate_hz, self.settings, self.kinematics, {}
        )
        """The filter of the grown envelopes alone (module doc: ``outpaced``)."""
        self.fallback.swap(outpaced(self.filter.constraints))
        self.filter.loop.log_stops = self.fallback.loop.log_stops = False
        self.stop_log = LoopState()
        """Logs the stops this filter answers with (``loop_state``: the inner filters' are quiet)."""
        self.map, self.captured_at, self.covered_until = safety_map, float(captured_at), now + self.horizon
        self.envelopes = EnvelopeCache()
        """The envelopes of parts that did not change, kept between updates."""
        self._pending: tuple[SafetyMap, float, float, ConstraintSet] | None = None
        self._lock = threading.Lock()
        self.swaps = 0
        """Map updates swapped in so far."""
        self.build_seconds: list[float] = []
        """Compute time [s] of each update's rows (in ``update``, or in a regrowing step)."""

    @property
    def barrier_names(self) -> tuple[str, ...]:
        """The rows' names of the map in use."""
        return self.filter.barrier_names

    @property
    def constraints(self) -> ConstraintSet:
        """The rows of the map in use."""
        return self.filter.constraints

    def warm_up(self, q: np.ndarray | None = None) -> None:
        """``SafetyFilter.warm_up`` of every filter."""
        self.filter.warm_up(q)
        self.fallback.warm_up(q)

    def latch_orientation(self, q: np.ndarray) -> None:
        """``SafetyFilter.latch_orientation``."""
        self.filter.latch_orientation(q)
        self.fallback.R_des = self.filter.R_des

    def age(self, now: float) -> float:
        """How old [s] the view of the map in use is at ``now``."""
        return now - self.captured_at

    def update(
        self, safety_map: SafetyMap, captured_at: float, now: float, installed_by: float | None = None
    ) -> None:
        """Build the rows of a map seen at ``captured_at`` [s], at the clock's ``now`` [s], grown
        for a swap at ``installed_by`` [s] (default ``now``; a perception thread that the loop
        steps beside passes ``now`` + the build time + one period); the next step swaps them
        in (thread-safe), or rebuilds them if it comes more than one period after
        ``installed_by``. A view older than the one in use is ignored."""
        if captured_at < self.captured_at:
            return
        ready = now if installed_by is None else max(now, installed_by)
        rows = self._rows(safety_map, captured_at, ready)
        with self._lock:
            if self._pending is None or captured_at >= self._pending[1]:
                self._pending = (safety_map, float(captured_at), ready + self.horizon, rows)

    def step(self, q: np.ndarray, u_cmd: np.ndarray, now: float | None = None) -> FilterResult:
        """The certified command at the clock's ``now`` [s] (default: ``clock()``;
        ``SafetyFilter.step``), after swapping in an update's rows or regrowing an old map's
        (module doc)."""
        if now is None:
            if self.clock is None:
                raise InvalidInputError("LiveFilter.step needs now [s], or a clock")
            now = self.clock()
        with self._lock:
            pending, self._pending = self._pending, None
        if pending is not None and now > pending[2] - self.horizon + self.period:  # built too long ago
            pending = (pending[0], pending[1], now + self.horizon, self._rows(pending[0], pending[1], now))
        if pending is None and now > self.covered_until:
            pending = (
                self.map,
                self.captured_at,
                now + self.horizon,
                self._rows(self.map, self.captured_at, now),
            )
        if pending is not None:
            self.map, self.captured_at, self.covered_until, rows = pending
            self.filter.swap(rows)
            built_for = self.covered_until - self.horizon  # the ``now`` the rows were grown for
            self.fallback.swap(outpaced(rows, lead_out=not self._stale(self.captured_at, built_for)))
            self.swaps += 1
        result = self.filter.step(q, u_cmd)
        if result.status in (FilterStatus.STOP_INFEASIBLE, FilterStatus.STOP_SOLVER_FAILED):
            self.fallback.R_des = self.filter.R_des
            kept = self.fallback.step(q, u_cmd)
            if not kept.status.stopped:
                kept.detail = (
                    f"no command keeps ahead of the moving objects ({result.detail}); " + kept.detail
                )
                kept.status = FilterStatus.OUTPACED if kept.status is FilterStatus.OK else kept.status
                result = kept
        if result.status.stopped:
            self.stop_log.stopped(result.status.value, result.detail)
        else:
            self.stop_log.moved(None)
        age = self.age(now)
        if age > self.settings.stale_after and not result.status.stopped:
            result.status = FilterStatus.STALE_MAP
            result.detail = f"map {age:.2f} s old: every envelope grows at the objects' speed bound"
        return result

    def _stale(self, captured_at: float, now: float) -> bool:
        """Whether a view captured at ``captured_at`` [s] is stale at ``now`` [s] (module doc)."""
        return now - captured_at > self.settings.stale_after

    def _motion(self, safety_map: SafetyMap, captured_at: float, now: float) -> dict:
        """{object: (speed bound [m/s], growth [m])} of every object that may move: a bound > 0,
        or 0 with the start-up growth of one at rest (module doc)."""
        reach = now - captured_at + self.horizon
        stale = self._stale(captured_at, now)
        bounds = self.settings.speed_bounds
        start_up = np.ceil(1e3 * bounds.at_rest * reach) / 1e3  # whole mm: unchanged parts hit the cache
        motion = {}
        for o in safety_map.objects:
            speed = bounds.of(o.alive, o.moving, stale)
            if speed > 0.0:
                motion[o.name] = (speed, speed * reach)
            elif start_up > 0.0:
                motion[o.name] = (0.0, float(start_up))
        return motion

    def _rows(self, safety_map: SafetyMap, captured_at: float, now: float) -> ConstraintSet:
        started = time.perf_counter()
        motion = self._motion(safety_map, captured_at, now)
        rows = constraints_from_map(
            safety_map, self.kinematics, self.semantic, self.settings, motion, self.envelopes
        )
        self.build_seconds.append(time.perf_counter() - started)
        return rows
