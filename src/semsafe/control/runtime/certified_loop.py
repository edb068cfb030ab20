"""CertifiedLoop: read q, ask for a command, certify, send; in real time, with a deadline watchdog.

Every period (``1 / rate_hz``) the loop reads the joint state from a ``RobotInterface``, asks the
command source for a TCP twist, turns it into joint velocities (``DifferentialIK``), certifies
them (``SafetyFilter.step``) and sends the result. Nothing but a fresh, certified command is
ever sent; anything else sends zero velocity and is reported:

* a stale state (the arm's stamp older than ``stale_after``) or a lost connection (``read``
  or ``send_velocity`` raises): zero, and a lost connection ends the run;
* a missed deadline (the step took longer than one period from state read to send): its late
  command is dropped, zero is sent;
* a stall (the command source or anything else blocks the loop): a watchdog thread sends zero
  once no command has been sent for ``timeout`` (1.5 periods by default), never the last one.

Each distinct zeroing is one watchdog stop (``LoopReport.watchdog_stops``, counted by kind in
``LoopReport.stops_by_kind``). The first stop of each kind in a run is logged as a warning, later
ones at info level (``-v``): a loop on a busy machine may miss a deadline every few seconds, and
the run's summary counts them all.
The filter's discrete-time guarantee must hold for commands held up to ``timeout``: build it
with ``FilterSettings(max_period=timeout)`` (``semsafe teleop`` does).
"""

from __future__ import annotations

import gc
import logging
import re
import sys
import threading
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from semsafe.control.certifier.safety_filter import FilterResult, SafetyFilter
from semsafe.control.runtime.diff_ik import DifferentialIK
from semsafe.exceptions import InvalidInputError, RobotConnectionError, interrupted_by_ctrl_c
from semsafe.robots.interface import JointReading, RobotInterface
from semsafe.robots.kinematics import Kinematics, KinematicsState

log = logging.getLogger(__name__)
TwistSource = Callable[[float, KinematicsState], np.ndarray]
"""Command source: (t [s] since the start, kinematic state) -> TCP twist (6,) [m/s, rad/s]."""
WATCHDOG_PERIODS = 1.5
"""The watchdog's default timeout, in loop periods."""
WATCHDOG_PACE = 0.001
"""[s] The watchdog's shortest sleep: it wakes at the deadline of the last command, or this late."""
SWITCH_INTERVAL = 0.0005
"""[s] The interpreter's thread switch interval while the loop runs (``run``)."""


@dataclass
class LoopStep:
    """What one loop step did (for recording and live views).

    Attributes:
        t: Time [s] since the start, at the state read.
        reading: The joint state read.
        state: Its kinematics.
        u_nominal: The command before certification (n,) [rad/s].
        result: The filter's answer (None without a filter).
        u_sent: What was sent (n,): the certified command, or zero.
        event: Why zero was sent instead ("" when the certified command went out).
    """

    t: float
    reading: JointReading
    state: KinematicsState
    u_nominal: np.ndarray
    result: FilterResult | None
    u_sent: np.ndarray
    event: str = ""


@dataclass
class LoopReport:
    """What a run did. Latencies run from the state read to the command sent.

    Attributes:
        steps: Loop steps taken.
        duration: Wall time [s] of the run.
        latencies: Read-to-send time [s] of every certified command sent.
        watchdog_stops: Distinct times zero was sent instead of a command (module doc).
        events: (t [s], reason) of each of them.
        disconnected: Whether the run ended on a lost connection.
        interrupted: Whether the run ended on Ctrl+C (KeyboardInterrupt), a normal stop.
    """

    steps: int = 0
    duration: float = 0.0
    latencies: list[float] = field(default_factory=list)
    watchdog_stops: int = 0
    events: list[tuple[float, str]] = field(default_factory=list)
    disconnected: bool = False
    interrupted: bool = False

    @property
    def stops_by_kind(self) -> dict[str, int]:
        """Watchdog stops per kind ("no command", "missed deadline", "stale state", "lost
        connection"), in order of first occurrence."""
        return dict(Counter(stop_kind(reason) for _, reason in self.events))

    @property
    def rate_hz(self) -> float:
        """Steps per second achieved."""
        return self.steps / self.duration if self.duration > 0 else 0.0

    def summary(self) -> dict:
        """``{"steps", "rate_hz", "latency_ms": {"median", "p99"}, "watchdog_stops",
        "watchdog_stops_by_kind"}``."""
        lat = 1e3 * np.asarray(self.latencies) if self.latencies else None
        return {
            "steps": self.steps,
            "rate_hz": round(self.rate_hz, 2),
            "latency_ms": None
            if lat is None
            else {"median": round(float(np.median(lat)), 3), "p99": round(float(np.percentile(lat, 99)), 3)},
            "watchdog_stops": self.watchdog_stops,
            "watchdog_stops_by_kind": self.stops_by_kind,
        }


def stop_kind(reason: str) -> str:
    """The kind of a watchdog stop's reason: "no command for 33 ms" -> "no command"."""
    return re.split(r" \(| for |:", reason, maxsplit=1)[0]


class CertifiedLoop:
    """The certified control loop of one robot (module doc).

    Args:
        robot: The arm.
        kinematics: Its kinematics (with the held object's spheres).
        filt: The safety filter, or None to send the nominal command (no filter).
        source: The command source (``TwistSource``).
        rate_hz: Loop rate [Hz].
        timeout: [s] The watchdog sends zero once no command was sent for this long
            (default 1.5 periods).
        stale_after: [s] A state older than this is stale (default 2 periods).
        ik: Differential IK (default: damped least squares with the start as posture).
        on_step: Called with every ``LoopStep`` (recording, live views); must be quick.
    """

    def __init__(
        self,
        robot: RobotInterface,
        kinematics: Kinematics,
        filt: SafetyFilter | None,
        source: TwistSource,
        rate_hz: float = 45.0,
        timeout: float | None = None,
        stale_after: float | None = None,
        ik: DifferentialIK | None = None,
        on_step: Callable[[LoopStep], None] | None = None,
    ) -> None:
        if not (np.isfinite(rate_hz) and 1.0 <= rate_hz <= 1000.0):
            raise InvalidInputError(f"rate_hz must lie in [1, 1000], got {rate_hz}")
        self.period = 1.0 / rate_hz
        self.timeout = WATCHDOG_PERIODS * self.period if timeout is None else float(timeout)
        self.stale_after = 2.0 * self.period if stale_after is None else float(stale_after)
        if not (self.timeout >= self.period and self.stale_after > 0):
            raise InvalidInputError("timeout must be at least one period and stale_after positive")
        self.robot, self.kinematics, self.filt, self.source = robot, kinematics, filt, source
        self.ik = ik or DifferentialIK()
        self.on_step = on_step
        self._lock = threading.Lock()
        self._last_send = 0.0
        self._zeroed = True
        self._running = False
        self._report = LoopReport()
        self._t0 = 0.0

    def run(self, duration: float, should_stop: Callable[[], bool] | None = None) -> LoopReport:
        """Run for ``duration`` [s] (or until ``should_stop()`` or Ctrl+C); the arm is left at zero
        velocity.

        Everything alive when the loop starts is frozen out of Python's garbage collector
        (``gc.freeze``), so a full collection during the run walks only what the run allocated,
        and the interpreter hands the GIL between threads every ``SWITCH_INTERVAL`` instead of
        5 ms, so a step does not wait out a busy thread's turn (a live map's row builds: 34
        watchdog stops in 6 s at 5 ms, 3 at 0.5 ms).
        """
        if not (np.isfinite(duration) and duration > 0):
            raise InvalidInputError(f"duration must be a positive number of seconds, got {duration}")
        try:
            self._warm_up()
        except (KeyboardInterrupt, SystemError) as exc:
            if not interrupted_by_ctrl_c(exc):
                raise
            self.robot.stop()
            return LoopReport(interrupted=True)
        gc.freeze()  # O(1); a gc.collect() first would delay the start by a full collection
        switch_interval = sys.getswitchinterval()
        sys.setswitchinterval(SWITCH_INTERVAL)
        self._report = report = LoopReport()
        self._t0 = start = time.monotonic()
        self._last_send, self._zeroed, self._running = start, False, True
        watchdog = threading.Thread(target=self._watch, name="semsafe-watchdog", daemon=True)
        watchdog.start()
        next_t = start
        try:
            while time.monotonic() - start < duration and not (should_stop and should_stop()):
                if not self._step(report):
                    break
                next_t += self.period
                pause = next_t - time.monotonic()
                if pause > 0:
                    time.sleep(pause)
                else:
                    next_t = time.monotonic()  # behind: do not try to catch up
        except (KeyboardInterrupt, SystemError) as exc:
            if not interrupted_by_ctrl_c(exc):
                raise
            report.interrupted = True
        finally:
            self._running = False
            watchdog.join(timeout=1.0)
            self.robot.stop()
            report.duration = time.monotonic() - start
            sys.setswitchinterval(switch_interval)
            gc.unfreeze()
        return report

    def _warm_up(self) -> None:
        """One untimed pass of the step's computations (the first call of a compiled kernel
        compiles or loads it), nothing sent."""
        reading = self.robot.read()
        state = self.kinematics.compute(reading.q)
        self.ik(state.J_tcp, np.zeros(6), reading.q)
        if self.filt is not None:
            self.filt.warm_up(reading.q)

    def _step(self, report: LoopReport) -> bool:
        """One period; False when the run must end (lost connection)."""
        t_read = time.monotonic()
        t = t_read - self._t0
        try:
            reading = self.robot.read()
        except RobotConnectionError as exc:
            self._zero(t, f"lost connection: {exc}")
            report.disconnected = True
            return False
        report.steps += 1
        state = self.kinematics.compute(reading.q)
        if t_read - reading.stamp > self.stale_after:
            self._zero(t, f"stale state ({1e3 * (t_read - reading.stamp):.0f} ms old)")
            self._publish(
                LoopStep(
                    t,
                    reading,
                    state,
                    np.zeros(self.kinematics.dof),
                    None,
                    np.zeros(self.kinematics.dof),
                    "stale",
                )
            )
            return True
        u_nominal = self.ik(state.J_tcp, self.source(t, state), reading.q)
        result = None if self.filt is None else self.filt.step(reading.q, u_nominal)
        u = u_nominal if result is None else result.u_cert
        event = ""
        with self._lock:
            now = time.monotonic()
            if now - t_read > self.period:
                event = f"missed deadline ({1e3 * (now - t_read):.0f} ms from read to send)"
            else:
                try:
                    self.robot.send_velocity(u)
                except RobotConnectionError as exc:
                    event = f"lost connection: {exc}"
                    report.disconnected = True
                else:
                    self._last_send, self._zeroed = now, False
                    report.latencies.append(now - t_read)
        if event:
            self._zero(t, event)
            u = np.zeros_like(u)
        self._publish(LoopStep(t, reading, state, u_nominal, result, u, event))
        return not report.disconnected

    def _watch(self) -> None:
        """The watchdog thread: zero once no command was sent for ``timeout``."""
        while self._running:
            left = self._last_send + self.timeout - time.monotonic()
            if left < 0.0:
                self._zero(time.monotonic() - self._t0, f"no command for {1e3 * self.timeout:.0f} ms")
            else:  # asleep until the deadline, not polling: the loop's steps need the interpreter
                time.sleep(max(left, WATCHDOG_PACE))

    def _zero(self, t: float, reason: str) -> None:
        """Send zero velocity; count and log it once per stop (not once per step)."""
        with self._lock:
            self.robot.stop()
            self._last_send = time.monotonic()  # zero is a command: the watchdog rearms
            if self._zeroed:
                return
            self._zeroed = True
            self._report.watchdog_stops += 1
            self._report.events.append((round(t, 4), reason))
            first = self._report.stops_by_kind[stop_kind(reason)] == 1
        if first:
            log.warning("watchdog: %s; zero velocity sent (later ones: counted in the run's summary)", reason)
        else:
            log.info("watchdog: %s; zero velocity sent", reason)

    def _publish(self, step: LoopStep) -> None:
        if self.on_step is not None:
            self.on_step(step)
