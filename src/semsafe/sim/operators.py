"""Operators that send end-effector twists: scripted waypoints and a careless teleoperator.

An operator is called at the control rate with the time [s] and the TCP pose, and returns a
twist (6,) = (linear [m/s], angular [rad/s]) in the world frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from semsafe.exceptions import InvalidInputError
from semsafe.world.scene import Scene

WORKSPACE_LO = np.array([0.2, -0.5, 0.02])
WORKSPACE_HI = np.array([0.8, 0.5, 0.75])
"""Box [m] that careless targets are drawn in (reachable by the FR3 over the table)."""


class WaypointOperator:
    """Moves the TCP through waypoints [m] at a capped speed, holding its orientation.

    twist = (clip(gain (w_k - p), speed), 0); the next waypoint is taken once within ``tol``.
    """

    def __init__(
        self,
        waypoints: Sequence[Sequence[float]],
        speed: float = 0.2,
        gain: float = 3.0,
        tol: float = 0.01,
    ) -> None:
        self.waypoints = np.asarray(waypoints, dtype=float).reshape(-1, 3)
        if len(self.waypoints) == 0 or not np.all(np.isfinite(self.waypoints)):
            raise InvalidInputError("waypoints must be a non-empty list of finite 3D points")
        self.speed, self.gain, self.tol = speed, gain, tol
        self.index = 0

    def __call__(self, t: float, p_tcp: np.ndarray, R_tcp: np.ndarray) -> np.ndarray:
        target = self.waypoints[self.index]
        if np.linalg.norm(target - p_tcp) < self.tol and self.index < len(self.waypoints) - 1:
            self.index += 1
            target = self.waypoints[self.index]
        v = self.gain * (target - p_tcp)
        norm = np.linalg.norm(v)
        if norm > self.speed:
            v *= self.speed / norm
        return np.concatenate([v, np.zeros(3)])


def hazard_boxes(scene: Scene, reach: float = 0.15, height: float = 0.3, t: float = 0.0) -> np.ndarray:
    """Boxes (K, 2, 3) [m] (lo, hi) a careless operator aims into, one per part of every object
    present at time t [s], where it is then.

    Each is the part's world bounding box grown by ``reach`` sideways and ``height`` upward,
    clipped to the workspace: aiming at a uniform point in it goes into, over and beside the
    object, where forbidden regions and collisions are.
    """
    boxes = []
    for ob in scene.objects:
        if not ob.motion.is_present(t):
            continue
        for part in ob.parts_at(t):
            corners = part.corners_world()
            lo = corners.min(axis=0) - np.array([reach, reach, 0.0])
            hi = corners.max(axis=0) + np.array([reach, reach, height])
            boxes.append([np.clip(lo, WORKSPACE_LO, WORKSPACE_HI), np.clip(hi, WORKSPACE_LO, WORKSPACE_HI)])
    return np.asarray(boxes, float).reshape(-1, 2, 3)


@dataclass
class CarelessOperator:
    """A seeded careless teleoperator (as in the paper's teleoperation experiments).

    It heads for a target drawn uniformly in a random object's hazard box (``hazard_boxes``),
    at the object's own centre with probability ``bump_prob`` (it bumps into things), or
    anywhere in the workspace with probability ``random_target_prob``, switching every
    ``dwell`` s (exponentially distributed), with white noise on top, all low-pass filtered:

        v_raw = clip(k (target - p), speed) + sigma_v n,   v <- v + (dt / tau) (v_raw - v),
        w_raw = sigma_w n',                                w <- w + (dt / tau) (w_raw - w),

    so it crosses forbidden regions and brushes objects often, and tilts the held object. In a
    moving ``scene`` each new target is drawn where the objects are at that time.
    """

    boxes: np.ndarray
    centres: np.ndarray
    seed: int = 0
    speed: float = 0.35
    gain: float = 2.0
    sigma_v: float = 0.15
    sigma_w: float = 0.6
    tau: float = 0.3
    dwell: float = 2.0
    random_target_prob: float = 0.2
    bump_prob: float = 0.25
    scene: Scene | None = None

    def __post_init__(self) -> None:
        if not (self.speed > 0 and self.gain >= 0 and self.tau > 0 and self.dwell > 0):
            raise InvalidInputError("speed, tau and dwell must be positive and gain non-negative")
        if not (0 <= self.random_target_prob <= 1 and 0 <= self.bump_prob <= 1):
            raise InvalidInputError("random_target_prob and bump_prob must lie in [0, 1]")
        self.rng = np.random.default_rng(self.seed)
        self._v = np.zeros(3)
        self._w = np.zeros(3)
        self._t_prev: float | None = None
        self._t_switch = 0.0
        self._target = self._pick(0.0)

    def _pick(self, t: float) -> np.ndarray:
        self._t_switch += self.rng.exponential(self.dwell)
        if self.scene is not None:
            self.boxes, self.centres = hazard_boxes(self.scene, t=t), object_centres(self.scene, t)
        if self.rng.random() < self.random_target_prob or len(self.boxes) == 0:
            return self.rng.uniform(WORKSPACE_LO, WORKSPACE_HI)
        lo, hi = self.boxes[self.rng.integers(len(self.boxes))]
        if self.rng.random() < self.bump_prob and len(self.centres):
            return self.centres[self.rng.integers(len(self.centres))].copy()
        return self.rng.uniform(lo, hi)

    def __call__(self, t: float, p_tcp: np.ndarray, R_tcp: np.ndarray) -> np.ndarray:
        dt = 0.0 if self._t_prev is None else t - self._t_prev
        self._t_prev = t
        if t >= self._t_switch:
            self._target = self._pick(t)
        v_goal = self.gain * (self._target - p_tcp)
        norm = np.linalg.norm(v_goal)
        if norm > self.speed:
            v_goal *= self.speed / norm
        v_raw = v_goal + self.sigma_v * self.rng.standard_normal(3)
        w_raw = self.sigma_w * self.rng.standard_normal(3)
        a = min(1.0, dt / self.tau)
        self._v += a * (v_raw - self._v)
        self._w += a * (w_raw - self._w)
        return np.concatenate([self._v, self._w])


def object_centres(scene: Scene, t: float = 0.0) -> np.ndarray:
    """Centres (K, 3) [m] of every part of the objects present at time t [s], clipped to the
    workspace."""
    present = [o for o in scene.objects if o.motion.is_present(t)]
    return np.clip(
        np.array([p.position for o in present for p in o.parts_at(t)]).reshape(-1, 3),
        WORKSPACE_LO,
        WORKSPACE_HI,
    )


def careless_operator(scene: Scene, seed: int) -> CarelessOperator:
    """The careless operator of the evaluation, aimed at this scene's objects."""
    moving = scene if scene.dynamic else None
    return CarelessOperator(hazard_boxes(scene), object_centres(scene), seed=seed, scene=moving)
