"""Live map updates from pixels: the scene's fixed cameras feed a ``MapTracker`` (``map_updates``).

At each capture the two fixed cameras (``camera.FIXED_POSES``, 640 x 480, the arm in view at
its joint positions then, colour without shadows) render the simulation's state; the tracker's
compute time is the update's latency (rendering is the camera's, not counted). Against the
scene's truth it also measures how well it tracks (``TrackingScore``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import mujoco
import numpy as np

from semsafe.perception.map_tracker import MapTracker, TrackerOptions
from semsafe.reasoning.backends import make_reasoner
from semsafe.sim.camera import FIXED_POSES, Cameras
from semsafe.world.safety_map import SafetyMap


@dataclass
class TrackingScore:
    """How the tracker followed the scene's truth during one episode.

    Attributes:
        pose_errors: Per update and tracked object that moved in the truth, the distance [m]
            between where the tracker and the truth put the object's t = 0 centre.
        moved: Names of the objects whose tracked pose changed by more than 1 cm.
        appeared: (name, delay [s]) per object added: time after the truth put it on the table.
        removed: (name, delay [s]) per object removed: time after the truth took it away.
        false_appeared, false_removed: Objects added that the truth does not have / removed
            while the truth still has them.
    """

    pose_errors: list[float] = field(default_factory=list)
    moved: set[str] = field(default_factory=set)
    appeared: list[tuple[str, float]] = field(default_factory=list)
    removed: list[tuple[str, float]] = field(default_factory=list)
    false_appeared: list[str] = field(default_factory=list)
    false_removed: list[str] = field(default_factory=list)

    def as_json(self) -> dict:
        """The episode's figures: pose errors [m] (median, max), delays [s], false events."""
        errors = self.pose_errors
        return {
            "objects_moved": sorted(self.moved),
            "pose_error_median_m": float(np.median(errors)) if errors else None,
            "pose_error_max_m": float(np.max(errors)) if errors else None,
            "appeared": [[n, float(d)] for n, d in self.appeared],
            "removed": [[n, float(d)] for n, d in self.removed],
            "false_appeared": list(self.false_appeared),
            "false_removed": list(self.false_removed),
        }


class TrackedUpdates:
    """Fixed cameras and a tracker, captured every ``period`` [s] (module doc)."""

    def __init__(
        self,
        sim,
        initial: SafetyMap,
        period: float = 0.1,
        options: TrackerOptions | None = None,
        backend: str = "rules",
        seed: int = 0,
    ) -> None:
        self.period, self.scene = period, sim.setup.scene
        reasoner = make_reasoner(backend)
        description = self.scene.description
        self.tracker = MapTracker(
            initial, sim.setup.kinematics, lambda held, names: reasoner(held, names, description), options
        )
        self.cameras = Cameras(sim.model, self.scene, sim.setup.robot.spheres, FIXED_POSES, shadows=False)
        self.rng = np.random.default_rng(seed)
        self.score = TrackingScore()
        self._start = {tr.obj.name: tr.pivot.copy() for tr in self.tracker.tracks}

    def capture(self, sim, t: float) -> tuple[SafetyMap, float]:
        mujoco.mj_forward(sim.model, sim.data)
        q = sim.data.qpos[sim.qadr].copy()
        frames = [
            self.cameras.render(sim.data, i, q, self.rng, f"{t:.3f}/{i}", t) for i in range(len(FIXED_POSES))
        ]
        started = time.perf_counter()
        safety_map = self.tracker.update(frames, t)
        compute = time.perf_counter() - started
        self._score(t)
        return safety_map, compute

    def _score(self, t: float) -> None:
        s, truth = self.score, {o.name: o for o in self.scene.objects}
        for tr in self.tracker.tracks:
            if tr.yaw != 0.0 or np.abs(tr.shift).max() > 0.01:
                s.moved.add(tr.obj.name)
            ob = truth.get(tr.obj.name)
            if ob is None or not ob.motion.moves or tr.obj.name not in self._start:
                continue
            R, shift = tr.transform()
            tracked = R @ self._start[tr.obj.name] + shift
            R_true, t_true = ob.motion.transform(t)
            s.pose_errors.append(
                float(np.linalg.norm(tracked - (R_true @ self._start[tr.obj.name] + t_true)))
            )
        for name, at in self.tracker.appeared[len(s.appeared) + len(s.false_appeared) :]:
            ob = truth.get(name)
            if ob is None or not ob.motion.is_present(at):
                s.false_appeared.append(name)
            else:
                s.appeared.append((name, at - ob.motion.present[0]))
        for name, at in self.tracker.removed[len(s.removed) + len(s.false_removed) :]:
            ob = truth.get(name)
            if ob is not None and ob.motion.is_present(at):
                s.false_removed.append(name)
            else:
                s.removed.append((name, at - (ob.motion.present[1] if ob else at)))

    def close(self) -> None:
        """Free the cameras' renderer."""
        self.cameras.close()
