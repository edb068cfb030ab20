"""From a Scene to the pieces a run needs: kinematics, filters per mode, ground truth.

Modes (the columns of the paper's Table II):

* ``none``: the command goes to the robot unfiltered;
* ``geometric``: environment collision, table, self collision and joint limits only;
* ``semantic``: all of those, plus the scene's forbidden regions for the held object, caution
  (scaled class-K functions) and, when the rotation is constrained, the soft rotation cost.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from semsafe.control.constraint_builder import (
    FilterGains,
    ForbiddenRegion,
    Obstacle,
    build_constraints,
)
from semsafe.control.discrete_margin import DiscreteMargin
from semsafe.control.rotation_cost import RotationCost
from semsafe.control.safety_filter import SafetyFilter
from semsafe.exceptions import SceneError, UnknownNameError
from semsafe.geometry.relations import relation_regions
from semsafe.robots.fr3 import fr3_spec
from semsafe.robots.kinematics import Kinematics
from semsafe.robots.loader import load_robot
from semsafe.robots.spec import RobotSpec, held_object_spheres
from semsafe.sim.ground_truth import GroundTruth
from semsafe.sim.perceived_geometry import perceived_geometry
from semsafe.world.scene import Scene

MODES = ("none", "geometric", "semantic")
GEOMETRIES = ("primitives", "fitted")


@dataclass
class FilterSettings:
    """Tunable parameters of the filters built for a scene."""

    gains: FilterGains = field(default_factory=FilterGains)
    margin: DiscreteMargin = field(default_factory=DiscreteMargin)
    rotation: RotationCost = field(default_factory=RotationCost)
    max_joint_speed: float | None = 1.5
    solver: str = "daqp"


class SceneSetup:
    """Robot, held object, obstacles and regions of one scene.

    ``geometry`` chooses what the filter sees: the scene file's primitives, or superquadric
    envelopes fitted to simulated partial, noisy clouds (``perceived_geometry``). Ground truth
    always uses the primitives and the exact relation boxes.
    """

    def __init__(
        self, scene: Scene, settings: FilterSettings | None = None, geometry: str = "primitives"
    ) -> None:
        if geometry not in GEOMETRIES:
            raise UnknownNameError("geometry", geometry, GEOMETRIES)
        self.scene = scene
        self.settings = settings or FilterSettings()
        self.robot: RobotSpec = fr3_spec() if scene.robot == "fr3" else load_robot(scene.robot)
        held = ()
        if scene.held is not None:
            body, tcp_pos, tcp_rot = Kinematics(self.robot).tcp_frame()
            last_link = max(sp.link_index for sp in self.robot.spheres)
            held = held_object_spheres(scene.held.shape, scene.held.size, body, tcp_pos, tcp_rot, last_link)
        self.kinematics = Kinematics(self.robot, held)
        n_arm = len(self.robot.spheres)
        self.held_indices = list(range(n_arm, n_arm + len(held)))
        self.true_regions = [
            ForbiddenRegion(obj, rel, relation_regions(list(scene.object(obj).parts), rel, scene.workspace))
            for obj, rel in scene.semantic.relations
        ]
        if geometry == "fitted":
            self.obstacles, self.regions = perceived_geometry(scene)
        else:
            self.obstacles = [Obstacle(o.name, o.parts) for o in scene.objects]
            self.regions = self.true_regions
        self.start_q = scene.start_q if scene.start_q is not None else self.robot.q_home.copy()
        if self.start_q.shape != (self.robot.dof,):
            raise SceneError(
                scene.path, "start_q", f"must have {self.robot.dof} values for {self.robot.name}"
            )

    def make_filter(self, mode: str, rate_hz: float) -> SafetyFilter | None:
        """The filter of a mode (None for ``none``)."""
        if mode not in MODES:
            raise UnknownNameError("mode", mode, MODES)
        if mode == "none":
            return None
        s = self.settings
        semantic = mode == "semantic" and self.scene.held is not None
        constraints = build_constraints(
            self.kinematics,
            self.held_indices,
            self.obstacles,
            self.regions if semantic else (),
            frozenset(self.scene.semantic.caution) if semantic else frozenset(),
            s.gains,
            s.margin,
        )
        rotation = s.rotation if semantic and self.scene.semantic.rotation_constrained else None
        return SafetyFilter(
            self.kinematics,
            constraints,
            rate_hz,
            s.margin,
            rotation,
            s.max_joint_speed,
            s.gains.joint_limits,
            s.solver,
        )

    def ground_truth(self) -> GroundTruth:
        """The exact check of every constraint of the semantic mode."""
        exempt = self.robot.table_exempt
        names = [s.name for s in self.kinematics.spheres]
        regions = (
            []
            if self.scene.held is None
            else [(r.obj, r.relation, part) for r in self.true_regions for part in r.parts]
        )
        return GroundTruth(
            radii=self.kinematics.radii,
            held=np.array(self.held_indices, dtype=int),
            table_checked=np.array([i for i, n in enumerate(names) if n not in exempt], dtype=int),
            self_pairs=np.array(self.kinematics.self_pairs, dtype=int).reshape(-1, 2),
            obstacles=[(o.name, p) for o in self.scene.objects for p in o.parts],
            regions=regions,
            q_min=self.robot.q_min,
            q_max=self.robot.q_max,
            v_max=self.robot.v_max,
        )
