"""A SafetyFilter from a safety map and a robot alone: the entry point on a real robot.

Modes (the columns of the paper's Table II):

* ``none``: no filter (None), the command goes to the robot unfiltered;
* ``geometric``: environment collision with every object's envelopes, the table, self
  collision and joint limits;
* ``semantic``: all of those, plus the map's forbidden regions for the held object, caution
  (scaled class-K functions) and, when the context constrains it, the soft rotation cost.

The held object's covering spheres come from the map's held object (name, shape, size); a map
without one gives the geometric filter in both modes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from semsafe.control.barriers.constraint_builder import (
    FilterGains,
    ForbiddenRegion,
    Obstacle,
    build_constraints,
)
from semsafe.control.barriers.discrete_margin import DiscreteMargin
from semsafe.control.certifier.rotation_cost import RotationCost
from semsafe.control.certifier.safety_filter import SafetyFilter
from semsafe.exceptions import UnknownNameError
from semsafe.robots.fr3 import fr3_spec
from semsafe.robots.kinematics import Kinematics, kinematics_holding
from semsafe.robots.spec import RobotSpec
from semsafe.world.safety_map import SafetyMap

MODES = ("none", "geometric", "semantic")


@dataclass
class FilterSettings:
    """Tunable parameters of the filters built from a map."""

    gains: FilterGains = field(default_factory=FilterGains)
    margin: DiscreteMargin = field(default_factory=DiscreteMargin)
    rotation: RotationCost = field(default_factory=RotationCost)
    max_joint_speed: float | None = 1.5
    solver: str = "active-set"
    max_period: float | None = None
    """[s] Longest period the loop may take (``SafetyFilter``); None: exactly 1 / rate."""


def filter_from_map(
    safety_map: SafetyMap,
    robot: RobotSpec | None = None,
    mode: str = "semantic",
    rate_hz: float = 45.0,
    settings: FilterSettings | None = None,
    kinematics: tuple[Kinematics, list[int]] | None = None,
) -> SafetyFilter | None:
    """The filter of ``mode`` (module doc) for ``robot`` (default: the FR3) at ``rate_hz`` [Hz].

    ``kinematics`` (the arm with the held object's spheres, and their indices) may be passed
    to share one model with a simulation; by default it is built from the map's held object.
    """
    if mode not in MODES:
        raise UnknownNameError("mode", mode, MODES)
    if mode == "none":
        return None
    s = settings or FilterSettings()
    held = safety_map.held
    if kinematics is None:
        kinematics = kinematics_holding(
            robot or fr3_spec(), held.shape if held else None, held.size if held else ()
        )
    kin, held_indices = kinematics
    semantic = mode == "semantic" and held is not None
    context = safety_map.context
    obstacles = [Obstacle(o.name, o.parts) for o in safety_map.objects]
    regions = [ForbiddenRegion(r.obj, r.relation, r.parts) for r in safety_map.regions] if semantic else []
    constraints = build_constraints(
        kin,
        held_indices,
        obstacles,
        regions,
        frozenset(context.caution) if semantic else frozenset(),
        s.gains,
        s.margin,
    )
    rotation = s.rotation if semantic and context.rotation == "constrained" else None
    return SafetyFilter(
        kin,
        constraints,
        rate_hz,
        s.margin,
        rotation,
        s.max_joint_speed,
        s.gains.joint_limits,
        s.solver,
        s.max_period,
    )
