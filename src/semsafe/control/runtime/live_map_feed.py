"""LiveMapFeed: a perception thread that sends live filters a fresh map every period.

Every ``period`` [s] of the loop's clock the feed captures a map (``capture(t)``: the world as
a view at time t [s] sees it), builds every filter's rows from it (``LiveFilter.update``, in
this thread: the build is part of the map's latency, the control loop only swaps the rows in)
and hands the map to ``on_map`` (the live view). The rows are grown for a swap up to
``BUILD_ALLOWANCE`` [s] plus one control period after the build starts, so the loop, which
steps beside the feed, never has to rebuild them itself (a missed deadline). A capture that
raises is logged and skipped: the filters' maps age and, past ``stale_after``, report ``stale
map`` and grow (the safe side).
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable, Sequence

from semsafe.control.certifier.live_filter import LiveFilter
from semsafe.world.safety_map import SafetyMap

log = logging.getLogger(__name__)

BUILD_ALLOWANCE = 0.02
"""[s] The rows' build time allowed for (the desk's p95 is 16 ms; ``benchmarks/live_map.py``)."""


class LiveMapFeed:
    """The feed's thread (module doc); a context manager that stops it on exit.

    Args:
        capture: t [s] -> the map seen at t.
        filters: The live filters to update.
        clock: The loop's clock () -> t [s] (the filters' own).
        period: [s] Between two captures.
        on_map: Called with each map after the filters' rows are built.
    """

    def __init__(
        self,
        capture: Callable[[float], SafetyMap],
        filters: Sequence[LiveFilter],
        clock: Callable[[], float],
        period: float = 0.1,
        on_map: Callable[[SafetyMap], None] | None = None,
    ) -> None:
        self.capture, self.filters, self.clock, self.period, self.on_map = (
            capture,
            list(filters),
            clock,
            float(period),
            on_map,
        )
        self.latencies: list[float] = []
        """Each update's latency [s]: capture time -> every filter's rows built."""
        self.failures = 0
        """Captures that raised (skipped)."""
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="semsafe-live-map", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        due = self.clock()  # the first view at once: the filters' first map ages from its start
        while not self._stop.wait(max(0.0, due - self.clock())):
            t = self.clock()
            if t < due:  # a clock slower than the wall's (a simulation not yet started, or behind)
                continue
            due = due + self.period if due + self.period > t else t + self.period  # late: no burst
            try:
                safety_map = self.capture(t)
            except Exception:  # a lost camera: the map ages and the filters grow (module doc)
                self.failures += 1
                log.warning("live map: capture %d failed, the map ages", self.failures, exc_info=True)
                continue
            for f in self.filters:
                now = self.clock()
                f.update(safety_map, t, now, now + BUILD_ALLOWANCE + f.period)
            self.latencies.append(self.clock() - t)
            if self.on_map is not None:
                self.on_map(safety_map)

    def close(self) -> None:
        """Stop the thread (waits for the update in progress)."""
        self._stop.set()
        self._thread.join(timeout=5.0)

    def __enter__(self) -> LiveMapFeed:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
