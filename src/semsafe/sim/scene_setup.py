"""From a Scene to the pieces a run needs: the robot, the safety map the filters read, ground truth.

The filters are built from a ``SafetyMap`` alone (``control.certifier.map_filter``), as on a real robot;
the scene file is the simulator's ground truth. The map is the scene's primitives and its
``semantic:`` block (``primitives``), superquadrics fitted to simulated partial clouds with
that block (``fitted``), or whatever is passed in (``perceived``: the pipeline's map from
rendered frames, ``sim.perceived_map``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from semsafe.control.certifier.live_filter import LiveFilter
from semsafe.control.certifier.map_filter import MODES, FilterSettings, filter_from_map
from semsafe.control.certifier.safety_filter import SafetyFilter
from semsafe.control.runtime.diff_ik import reach_pose
from semsafe.exceptions import InvalidInputError, SceneError, SemsafeError, UnknownNameError
from semsafe.geometry.rotations import rpy_to_matrix
from semsafe.robots.kinematics import kinematics_holding
from semsafe.robots.loader import resolve_robot
from semsafe.robots.spec import RobotSpec
from semsafe.sim.ground_truth import GroundTruth
from semsafe.world.safety_map import SafetyMap, safety_map_from_scene
from semsafe.world.scene import Scene

__all__ = ["GEOMETRIES", "MODES", "FilterSettings", "SceneSetup"]
GEOMETRIES = ("primitives", "fitted", "perceived")


class SceneSetup:
    """Robot, held object, the filters' safety map and the exact regions of one scene.

    Ground truth always uses the scene's primitives, the exact relation boxes of its
    ``semantic:`` block and its held object.
    """

    def __init__(
        self,
        scene: Scene,
        settings: FilterSettings | None = None,
        geometry: str = "primitives",
        safety_map: SafetyMap | None = None,
    ) -> None:
        if geometry not in GEOMETRIES:
            raise UnknownNameError("geometry", geometry, GEOMETRIES)
        self.scene = scene
        self.settings = settings or FilterSettings()
        self.robot: RobotSpec = resolve_robot(scene.robot)
        held = scene.held
        self.kinematics, self.held_indices = kinematics_holding(
            self.robot, held.shape if held else None, held.size if held else ()
        )
        self.true_regions = [
            (obj, rel, scene.relation_regions(obj, rel)) for obj, rel in scene.semantic.relations
        ]
        if safety_map is None and geometry == "perceived":
            raise SemsafeError(
                "geometry 'perceived' needs its safety map (sim.perceived_map.perceived_safety_map)"
            )
        if safety_map is None and geometry == "fitted":
            from semsafe.sim.perceived_geometry import fitted_safety_map

            safety_map = fitted_safety_map(scene)
        self.safety_map = safety_map or safety_map_from_scene(scene)
        self.start_q = scene.start_q if scene.start_q is not None else self._task_start()
        if self.start_q.shape != (self.robot.dof,):
            raise SceneError(
                scene.path, "start_q", f"must have {self.robot.dof} values for {self.robot.name}"
            )
        outside = np.flatnonzero((self.start_q < self.robot.q_min) | (self.start_q > self.robot.q_max))
        if outside.size:
            j = int(outside[0])
            raise SceneError(
                scene.path,
                f"start_q[{j}]",
                f"{self.start_q[j]:.4f} rad is outside {self.robot.name}'s joint limits "
                f"[{self.robot.q_min[j]:.4f}, {self.robot.q_max[j]:.4f}]",
            )

    def _task_start(self) -> np.ndarray:
        """The home configuration, or with a task and no ``start_q`` the configuration holding the
        object at the task's pick position with the home TCP orientation turned by its yaw."""
        home = self.robot.q_home.copy()
        task = self.scene.task
        if task is None:
            return home
        try:
            R_pick = rpy_to_matrix([0.0, 0.0, task.yaw]) @ self.kinematics.compute(home).R_tcp
            return reach_pose(self.kinematics, task.pick, R_pick, home)
        except InvalidInputError as exc:
            raise SceneError(self.scene.path, "task.pick", str(exc)) from exc

    def make_filter(self, mode: str, rate_hz: float) -> SafetyFilter | None:
        """The filter of a mode (None for ``none``), built from the safety map alone."""
        if mode == "none":
            return None
        return filter_from_map(
            self.safety_map, self.robot, mode, rate_hz, self.settings, (self.kinematics, self.held_indices)
        )

    def make_live_filter(
        self, mode: str, rate_hz: float, clock: Callable[[], float] | None = None
    ) -> LiveFilter | None:
        """The filter of a mode following a live map (``live_filter``) that starts from the
        safety map, seen at t = 0 (None for ``none``); ``clock``: ``LiveFilter``'s."""
        if mode == "none":
            return None
        kinematics = (self.kinematics, self.held_indices)
        return LiveFilter(self.safety_map, self.robot, mode, rate_hz, self.settings, kinematics, clock=clock)

    def ground_truth(self) -> GroundTruth:
        """The exact check of every constraint of the semantic mode."""
        exempt = self.robot.table_exempt
        names = [s.name for s in self.kinematics.spheres]
        dynamic = {o.name for o in self.scene.objects if o.motion.dynamic}
        regions = (
            []
            if self.scene.held is None
            else [
                (obj, rel, part)
                for obj, rel, parts in self.true_regions
                if obj not in dynamic
                for part in parts
            ]
        )
        relations = [] if self.scene.held is None else self.scene.semantic.relations
        moving = [
            (o, [rel for obj, rel in relations if obj == o.name])
            for o in self.scene.objects
            if o.name in dynamic
        ]
        return GroundTruth(
            radii=self.kinematics.radii,
            held=np.array(self.held_indices, dtype=int),
            table_checked=np.array([i for i, n in enumerate(names) if n not in exempt], dtype=int),
            self_pairs=np.array(self.kinematics.self_pairs, dtype=int).reshape(-1, 2),
            obstacles=[(o.name, p) for o in self.scene.objects if o.name not in dynamic for p in o.parts],
            regions=regions,
            q_min=self.robot.q_min,
            q_max=self.robot.q_max,
            v_max=self.robot.v_max,
            moving=moving,
            scene=self.scene,
        )
