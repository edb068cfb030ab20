"""SimRobot: a scene's simulated FR3 behind the same ``RobotInterface`` as a real one.

The scene's MuJoCo model (``mujoco_scene``) runs in a background thread, paced to the wall
clock: every millisecond or so it steps the physics (1 kHz) up to the time elapsed since the
start, holding the last commanded joint velocity for at most ``hold`` [s] after it was sent and
braking to rest after that, as an FR3 does when its commands stop coming (``FrankyRobot``'s
``hold``). Without that limit a starved loop (its thread not run for 0.1 s on a loaded machine,
the physics thread catching up at once) moved the arm on a command for longer than its
certificate covers.
The certified loop (``control.runtime.certified_loop``) therefore drives it exactly as it drives an FR3:
it reads the state, certifies, sends, in real time. ``pause`` freezes the physics and its
state stamps (a robot that stopped talking), for tests of the loop's watchdog. A moving scene's
objects are placed where they are at every physics step, at the scene's time
``scene_time()`` [s]: 0 until the first command is sent, so the scene's script runs from the
start of the run whatever the set-up before it took (a view's server, a loaded machine: 4 s
once, the laptop then already under the cup).
"""

from __future__ import annotations

import threading
import time

import mujoco
import numpy as np

from semsafe.exceptions import InvalidInputError, RobotConnectionError
from semsafe.robots.interface import JointReading, RobotInterface
from semsafe.sim.mujoco_scene import build_model, place_objects
from semsafe.sim.scene_setup import SceneSetup

PACE = 0.001
"""[s] How often the physics thread catches up with the wall clock."""


class SimRobot(RobotInterface):
    """The scene's arm in MuJoCo, in real time (module doc).

    Args:
        setup: The scene (its arm, objects and held object).
        physics_hz: Physics rate [Hz].
        hold: [s] How long a command is held after it was sent (module doc).
    """

    def __init__(self, setup: SceneSetup, physics_hz: float = 1000.0, hold: float = 0.1) -> None:
        if not (np.isfinite(hold) and hold > 0.0):
            raise InvalidInputError(f"hold must be a positive time [s], got {hold}")
        self.setup = setup
        self.hold = hold
        self._sent = -np.inf
        """The clock (``time.monotonic``) [s] when the last command was sent."""
        kin = setup.kinematics
        self.dof = kin.dof
        self.model = build_model(setup.scene, kin, physics_hz)
        self.data = mujoco.MjData(self.model)
        self._qadr = np.array([self.model.joint(j).qposadr[0] for j in kin.spec.joints])
        self._dadr = np.array([self.model.joint(j).dofadr[0] for j in kin.spec.joints])
        self._lock = threading.Lock()
        self._running = True
        self._paused = False
        self._stamp = time.monotonic()
        self.started: float | None = None
        """The clock (``time.monotonic``) [s] at the scene's time 0: the first command's."""
        self.move_to(setup.start_q)
        self._thread = threading.Thread(target=self._physics, name="semsafe-sim-robot", daemon=True)
        self._thread.start()

    def _physics(self) -> None:
        """Step the physics up to the wall clock, every ``PACE`` s, until closed."""
        dt = self.model.opt.timestep
        t_sim = self._stamp
        scene = self.setup.scene
        while self._running:
            now = time.monotonic()
            with self._lock:
                if self._paused:
                    t_sim = now
                while t_sim + dt <= now and not self._paused:
                    if t_sim + dt - self._sent > self.hold:  # no command for too long: brake
                        self.data.ctrl[:] = 0.0
                    if scene.dynamic:
                        place_objects(self.model, self.data, scene, self.scene_time(t_sim + dt))
                    mujoco.mj_step(self.model, self.data)
                    t_sim += dt
                    self._stamp = t_sim
            time.sleep(PACE)

    def read(self) -> JointReading:
        with self._lock:
            if not self._running:
                raise RobotConnectionError("the simulated robot is closed")
            return JointReading(
                self.data.qpos[self._qadr].copy(), self.data.qvel[self._dadr].copy(), self._stamp
            )

    def send_velocity(self, u: np.ndarray) -> None:
        u = np.asarray(u, float)
        if u.shape != (self.dof,) or not np.isfinite(u).all():
            raise InvalidInputError(f"u must be {self.dof} finite joint velocities, got {u!r}")
        with self._lock:
            if not self._running:
                raise RobotConnectionError("the simulated robot is closed")
            self._sent = time.monotonic()
            if self.started is None:
                self.started = self._sent
            self.data.ctrl[:] = u

    def stop(self) -> bool:
        with self._lock:
            self.data.ctrl[:] = 0.0
        return self._running

    def scene_time(self, stamp: float | None = None) -> float:
        """The scene's time [s] of a reading's ``stamp`` (default: of the latest physics step);
        0 before the first command (module doc)."""
        stamp = self._stamp if stamp is None else stamp
        return 0.0 if self.started is None else max(0.0, stamp - self.started)

    def move_to(self, q: np.ndarray) -> None:
        with self._lock:
            mujoco.mj_resetData(self.model, self.data)
            self.data.qpos[self._qadr] = np.asarray(q, float)
            if self.setup.scene.dynamic:
                place_objects(self.model, self.data, self.setup.scene, self.scene_time())
            mujoco.mj_forward(self.model, self.data)

    def pause(self, paused: bool = True) -> None:
        """Freeze (or resume) the physics and the state stamps: a robot that stopped talking."""
        with self._lock:
            self._paused = paused

    def close(self) -> None:
        self.stop()
        self._running = False
        self._thread.join(timeout=1.0)
