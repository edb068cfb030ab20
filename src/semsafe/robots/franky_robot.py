"""FrankyRobot: a Franka FR3 (or franky-sim, its libfranka-protocol simulator) as a ``RobotInterface``.

Built on franky-control (``pip install 'semsafe[franky]'``), the maintained Python library over
libfranka. Each ``send_velocity`` starts a ``JointVelocityMotion`` asynchronously; it replaces
the running one and holds its target for ``hold`` s only, so an arm whose commands stop coming
brakes by itself even if the loop's own watchdog is gone. ``read`` stamps a state when the
robot's clock (``RobotState.time``) advances: a server that died leaves franky's cached state
frozen, which the loop sees as stale. Every franky error becomes ``RobotConnectionError``.

Connecting, libfranka gives the calling thread the highest real-time priority (SCHED_FIFO
99) whenever it may (as root), and every thread and process started from it later inherits it.
With ``realtime`` (a real FR3 on a real-time kernel) that is kept; without, the thread's own
policy is restored at once: a test suite run as root had run every test after the FR3
adapter's at FIFO 99, out of reach of the load beside it.

Try it without a robot: ``franky-sim -s mujoco --hostname 127.0.0.1`` serves a simulated FR3,
then ``semsafe teleop SCENE --robot franky --ip 127.0.0.1``.
"""

from __future__ import annotations

import contextlib
import os
import socket
import threading
import time

import numpy as np

from semsafe.exceptions import InvalidInputError, RobotConnectionError, SemsafeError
from semsafe.robots.interface import JointReading, RobotInterface

DOF = 7


def _franky():
    try:
        import franky
    except ImportError as exc:
        raise SemsafeError("the FR3 adapter needs franky-control: pip install 'semsafe[franky]'") from exc
    return franky


@contextlib.contextmanager
def thread_scheduling_kept(keep: bool = True):
    """Restore the calling thread's scheduling policy and priority on exit (``keep``): around a
    ``franky.Robot(...)``, which makes the thread real-time when it can (module doc)."""
    policy, priority = os.sched_getscheduler(0), os.sched_getparam(0)
    try:
        yield
    finally:
        if keep:
            os.sched_setscheduler(0, policy, priority)


class FrankyRobot(RobotInterface):
    """An FR3 at ``host`` through franky (module doc).

    Args:
        host: The robot's (or franky-sim's) address.
        dynamics_factor: franky's relative dynamics factor in (0, 1]: scales the velocity,
            acceleration and jerk limits its motions respect.
        hold: [s] How long the arm holds a velocity command without a new one.
        realtime: Demand a real-time kernel (as on a real FR3); off for franky-sim.
    """

    def __init__(
        self, host: str, dynamics_factor: float = 1.0, hold: float = 0.1, realtime: bool = False
    ) -> None:
        if not (0.0 < dynamics_factor <= 1.0):
            raise InvalidInputError(f"dynamics_factor must lie in (0, 1], got {dynamics_factor}")
        if not (0.0 < hold <= 1.0):
            raise InvalidInputError(f"hold must lie in (0, 1] s, got {hold}")
        self._franky = franky = _franky()
        _check_answers(host)
        self.dof = DOF
        self._hold = franky.Duration(max(1, round(hold * 1000)))
        config = franky.RealtimeConfig.Enforce if realtime else franky.RealtimeConfig.Ignore
        try:
            with thread_scheduling_kept(not realtime):
                self._robot = franky.Robot(host, realtime_config=config)
            self._robot.relative_dynamics_factor = dynamics_factor
        except Exception as exc:  # franky raises its own exception types, not one root
            raise RobotConnectionError(f"cannot connect to the robot at {host}: {exc}") from exc
        self._lock = threading.Lock()
        self._robot_time: int | None = None
        self._stamp = time.monotonic()

    def read(self) -> JointReading:
        try:
            with self._lock:
                state = self._robot.state
            robot_time = state.time.to_msec()
            q, dq = np.array(state.q, float), np.array(state.dq, float)
        except Exception as exc:
            raise RobotConnectionError(f"cannot read the robot's state: {exc}") from exc
        if robot_time != self._robot_time:
            self._robot_time, self._stamp = robot_time, time.monotonic()
        return JointReading(q, dq, self._stamp)

    def send_velocity(self, u: np.ndarray) -> None:
        u = np.asarray(u, float)
        if u.shape != (self.dof,) or not np.isfinite(u).all():
            raise InvalidInputError(f"u must be {self.dof} finite joint velocities, got {u!r}")
        franky = self._franky
        try:
            with self._lock:
                self._robot.move(franky.JointVelocityMotion(u, duration=self._hold), asynchronous=True)
        except Exception as exc:
            raise RobotConnectionError(f"the robot refused a velocity command: {exc}") from exc

    def stop(self) -> bool:
        try:
            with self._lock:
                self._robot.move(self._franky.JointVelocityStopMotion(), asynchronous=True)
            return True
        except Exception:  # never raises (RobotInterface.stop); the hold timeout still brakes
            return False

    def move_to(self, q: np.ndarray) -> None:
        try:
            with self._lock:
                self._robot.move(self._franky.JointMotion(np.asarray(q, float).tolist()))
        except Exception as exc:
            raise RobotConnectionError(f"the robot could not move to the start: {exc}") from exc

    def close(self) -> None:
        self.stop()
        try:
            with self._lock:
                self._robot.join_motion(1.0)
        except Exception:
            pass


COMMAND_PORT = 1337
"""libfranka's TCP command port on the arm (franky-sim serves the same)."""


def _check_answers(host: str, timeout: float = 2.0) -> None:
    """Raise RobotConnectionError, in words a user can act on, unless something accepts a TCP
    connection on ``host``'s command port (libfranka's own message for a refused connection
    speaks of Desk's FCI feature, which misleads when nothing runs there at all)."""
    try:
        socket.create_connection((host, COMMAND_PORT), timeout=timeout).close()
    except OSError as exc:
        hint = "is franky-sim running? (franky-sim -s mujoco --hostname 127.0.0.1)"
        if host not in ("127.0.0.1", "localhost", "::1"):
            hint = "is the arm on, on this network, with FCI enabled in Desk?"
        raise RobotConnectionError(
            f"no robot answers at {host} (TCP port {COMMAND_PORT}: {exc.strerror or exc}): {hint}"
        ) from exc
