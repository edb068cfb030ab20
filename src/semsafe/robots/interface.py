"""RobotInterface: what the certified loop needs of an arm, real or simulated.

Three calls, all thread-safe (the loop's watchdog calls ``stop`` from its own thread):
``read`` the joint state, ``send_velocity`` a joint-velocity command that the arm holds until
the next one, and ``stop`` (zero velocity, best effort, never raises). ``move_to`` brings the
arm to a start configuration before a certified run (not certified itself: on a real robot,
clear the workspace first). Implementations: ``semsafe.sim.sim_robot.SimRobot`` (MuJoCo, real
time) and ``semsafe.robots.franky_robot.FrankyRobot`` (an FR3 through franky-control).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class JointReading:
    """One joint state read from the arm.

    Attributes:
        q: Joint positions (n,) [rad].
        dq: Joint velocities (n,) [rad/s].
        stamp: ``time.monotonic()`` [s] when the arm last reported a new state: a reading whose
            stamp lags the clock is stale (the arm stopped talking).
    """

    q: np.ndarray
    dq: np.ndarray
    stamp: float


class RobotInterface(ABC):
    """An arm under joint-velocity control (module doc). Use as a context manager."""

    dof: int

    @abstractmethod
    def read(self) -> JointReading:
        """The latest joint state; raises ``RobotConnectionError`` if the arm is unreachable."""

    @abstractmethod
    def send_velocity(self, u: np.ndarray) -> None:
        """Command joint velocity ``u`` (n,) [rad/s], held until the next command; raises
        ``RobotConnectionError`` if the arm is unreachable."""

    @abstractmethod
    def stop(self) -> bool:
        """Command zero velocity; never raises. Whether the arm took the command."""

    @abstractmethod
    def move_to(self, q: np.ndarray) -> None:
        """Bring the arm to configuration ``q`` (n,) [rad] (not certified) and hold it."""

    def close(self) -> None:
        """Stop the arm and release the connection."""
        self.stop()

    def __enter__(self) -> RobotInterface:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
