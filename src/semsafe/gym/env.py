"""SemsafeEnv: a scene's simulated FR3 as a Gymnasium environment (``pip install 'semsafe[gym]'``).

Each step holds one command for ``1 / rate_hz`` (the whole number of 1 ms physics steps that
fits, as in ``sim.rollout``); ground truth is checked at every physics step.

* Action: a TCP twist (6,) in [-1, 1], scaled to ``V_MAX`` [m/s] and ``W_MAX`` [rad/s] and
  turned into joint velocities by differential IK (``action="twist"``), or joint velocities
  (7,) [rad/s] within the arm's limits (``action="joint"``).
* Observation (flat, float64): q (7) [rad], dq (7) [rad/s], TCP position (3) [m] and
  quaternion (4, x y z w), held object's centre (3) [m], place target (3) [m]; with
  ``barriers=True`` also every semantic-filter barrier value h (m,).
* Place target: the ``place_target`` argument; else, in a scene with a task, one of the
  task's places drawn at each reset (``np_random``); else 15 cm in front of the start.
  ``reset(options={"place_target": p, "start_q": q})`` sets either for one episode.
* Reward: minus the held object's distance to the place target [m] each step, plus
  ``SUCCESS_BONUS`` when it arrives (within ``REACHED`` m): the episode terminates; it is
  truncated after ``max_steps``.
* ``info``: ``violations`` (physics steps in violation this step, by kind of
  ``VIOLATION_KINDS``), ``is_success``, ``u_applied`` (the joint velocity held [rad/s]).

The environment applies whatever it is given: ``SafetyFilterWrapper`` certifies the
commands of any policy before they reach it (``step_joint``).
"""

from __future__ import annotations

from typing import ClassVar

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from semsafe.control.runtime.diff_ik import DifferentialIK
from semsafe.exceptions import InvalidInputError
from semsafe.sim.ground_truth import VIOLATION_KINDS
from semsafe.sim.mujoco_scene import build_model, sphere_geom_ids
from semsafe.sim.scene_setup import SceneSetup
from semsafe.world.scene import Scene, load_scene

try:
    import gymnasium as gym
    from gymnasium import spaces
except ImportError as exc:  # pragma: no cover - the extra is in the test install
    raise ImportError("semsafe.gym needs gymnasium: pip install 'semsafe[gym]'") from exc

V_MAX, W_MAX = 0.25, 0.8
"""[m/s], [rad/s] A twist action of 1 asks for this much."""
REACHED = 0.03
"""[m] The held object has arrived when its centre is this close to the place target."""
SUCCESS_BONUS = 10.0
Q, DQ, TCP, QUAT, HELD, PLACE = (slice(0, 7), slice(7, 14), slice(14, 17), slice(17, 21),
                                 slice(21, 24), slice(24, 27))  # fmt: skip
"""Where each quantity sits in an observation (module doc); barrier values follow ``PLACE``."""


class SemsafeEnv(gym.Env):
    """One scene (module doc).

    Args:
        scene: A scene file path or a parsed ``Scene``.
        place_target: Where the held object should go (3,) [m] (default: module doc).
        action: ``"twist"`` or ``"joint"``.
        rate_hz: Control rate [Hz].
        max_steps: Steps before truncation.
        barriers: Append the semantic filter's barrier values to the observation.
    """

    metadata: ClassVar[dict] = {"render_modes": []}

    def __init__(
        self,
        scene: str | Scene,
        place_target: np.ndarray | None = None,
        action: str = "twist",
        rate_hz: float = 45.0,
        max_steps: int = 450,
        barriers: bool = False,
    ) -> None:
        if action not in ("twist", "joint"):
            raise InvalidInputError(f"action must be 'twist' or 'joint', got {action!r}")
        self.scene = scene if isinstance(scene, Scene) else load_scene(scene)
        self.setup = SceneSetup(self.scene)
        kin = self.kinematics = self.setup.kinematics
        self.model = build_model(self.scene, kin)
        self.data = mujoco.MjData(self.model)
        self.truth = self.setup.ground_truth()
        self.sphere_ids = sphere_geom_ids(self.model, kin)
        self._qadr = np.array([self.model.joint(j).qposadr[0] for j in kin.spec.joints])
        self._dadr = np.array([self.model.joint(j).dofadr[0] for j in kin.spec.joints])
        self.rate_hz, self.max_steps, self.action_kind = float(rate_hz), int(max_steps), action
        self.n_sub = max(1, int(np.floor(1.0 / (rate_hz * self.model.opt.timestep) + 1e-9)))
        self.ik = DifferentialIK(q_posture=self.setup.start_q)
        self._fixed_target = None if place_target is None else self._point(place_target, "place_target")
        self.place_target = self._default_target()
        self._barrier_filter = self.setup.make_filter("semantic", rate_hz) if barriers else None
        n_obs = 27 + (len(self._barrier_filter.barrier_names) if barriers else 0)
        self.observation_space = spaces.Box(-np.inf, np.inf, (n_obs,), np.float64)
        v = kin.spec.v_max
        self.action_space = (
            spaces.Box(-1.0, 1.0, (6,), np.float64)
            if action == "twist"
            else spaces.Box(-v, v, (7,), np.float64)
        )
        self._steps = 0

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        self.place_target = (
            self._point(options["place_target"], "place_target")
            if "place_target" in options
            else self._default_target()
        )
        q0 = np.asarray(options.get("start_q", self.setup.start_q), float)
        n = self.kinematics.dof
        if q0.shape != (n,) or not np.all(np.isfinite(q0)):
            raise InvalidInputError(f"start_q must be {n} finite joint angles, got {q0!r}")
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qadr] = q0
        mujoco.mj_forward(self.model, self.data)
        self._steps = 0
        return self._observation(), {"violations": dict.fromkeys(VIOLATION_KINDS, 0), "is_success": False}

    def step(self, action: np.ndarray):
        return self.step_joint(self.joint_command(action))

    # ------------------------------------------------------------------ the filter's side
    @property
    def q(self) -> np.ndarray:
        """Joint positions now (7,) [rad]."""
        return self.data.qpos[self._qadr].copy()

    def joint_command(self, action: np.ndarray) -> np.ndarray:
        """The joint velocity (7,) [rad/s] an action asks for (module doc)."""
        a = np.clip(
            np.asarray(action, float).reshape(self.action_space.shape),
            self.action_space.low,
            self.action_space.high,
        )
        if self.action_kind == "joint":
            return a
        state = self.kinematics.compute(self.q)
        return self.ik(state.J_tcp, np.concatenate([a[:3] * V_MAX, a[3:] * W_MAX]), state.q)

    def step_joint(self, u: np.ndarray):
        """Hold joint velocity ``u`` (7,) [rad/s] for one control period; the Gymnasium step."""
        u = np.clip(
            np.nan_to_num(np.asarray(u, float)), -self.kinematics.spec.v_max, self.kinematics.spec.v_max
        )
        self.data.ctrl[:] = u
        p = np.empty((self.n_sub, len(self.sphere_ids), 3))
        q = np.empty((self.n_sub, 7))
        dq = np.empty((self.n_sub, 7))
        for i in range(self.n_sub):
            mujoco.mj_step(self.model, self.data)
            p[i], q[i], dq[i] = (
                self.data.geom_xpos[self.sphere_ids],
                self.data.qpos[self._qadr],
                self.data.qvel[self._dadr],
            )
        flags = self.truth.check(p, q, dq)
        self._steps += 1
        distance = float(np.linalg.norm(self._held_centre() - self.place_target))
        success = distance < REACHED
        reward = -distance + (SUCCESS_BONUS if success else 0.0)
        info = {
            "violations": dict(zip(VIOLATION_KINDS, flags.sum(axis=0).tolist(), strict=True)),
            "is_success": success,
            "u_applied": u,
        }
        return self._observation(), reward, success, self._steps >= self.max_steps, info

    # ------------------------------------------------------------------ internals
    @staticmethod
    def _point(value, name: str) -> np.ndarray:
        p = np.asarray(value, float)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise InvalidInputError(f"{name} must be 3 finite coordinates [m], got {value!r}")
        return p

    def _default_target(self) -> np.ndarray:
        if self._fixed_target is not None:
            return self._fixed_target.copy()
        task = self.scene.task
        if task is not None:
            return task.places[int(self.np_random.integers(len(task.places)))].position.copy()
        return self.kinematics.compute(self.setup.start_q).p_tcp + np.array([0.15, 0.0, 0.0])

    def _held_centre(self) -> np.ndarray:
        state = self.kinematics.compute(self.q)
        held = self.setup.held_indices
        return state.p_spheres[held].mean(axis=0) if len(held) else state.p_tcp

    def _observation(self) -> np.ndarray:
        state = self.kinematics.compute(self.q)
        parts = [
            state.q,
            self.data.qvel[self._dadr],
            state.p_tcp,
            Rotation.from_matrix(state.R_tcp).as_quat(),
            self._held_centre(),
            self.place_target,
        ]
        if self._barrier_filter is not None:
            parts.append(self._barrier_filter.constraints.evaluate(state)[0])
        return np.concatenate(parts).astype(np.float64)
