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

from semsafe.control.barriers import fixed_spheres
from semsafe.control.barriers.constraint_builder import (
    EnvelopeCache,
    FilterGains,
    ForbiddenRegion,
    Grown,
    Obstacle,
    build_constraints,
)
from semsafe.control.barriers.constraint_set import ConstraintSet
from semsafe.control.barriers.discrete_margin import DiscreteMargin
from semsafe.control.certifier.rotation_cost import RotationCost
from semsafe.control.certifier.safety_filter import SafetyFilter
from semsafe.control.certifier.speed_bounds import SpeedBounds
from semsafe.exceptions import InvalidInputError, UnknownNameError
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
    speed_bounds: SpeedBounds = field(default_factory=SpeedBounds)
    """What moving objects and people are trusted not to exceed (``speed_bounds``)."""
    map_period: float = 0.1
    """[s] The expected time between two updates of a live map (``live_filter``)."""
    stale_after: float = 0.5
    """[s] Age of a live map's last view beyond which the filter reports ``stale_map``."""


def constraints_from_map(
    safety_map: SafetyMap,
    kinematics: tuple[Kinematics, list[int]],
    semantic: bool,
    settings: FilterSettings,
    motion: dict[str, tuple[float, float]] | None = None,
    envelopes: EnvelopeCache | None = None,
) -> ConstraintSet:
    """The rows of a map (module doc). ``motion`` gives an object's (speed bound [m/s], growth
    [m]): its envelopes and regions grown by the growth, its rows of the moving kind when the
    bound is > 0 (an object at rest with a growth: ``live_filter``'s start-up growth);
    with ``motion`` given (even empty) that kind is always there (``build_constraints``).
    ``envelopes`` keeps unchanged parts' envelopes between a live map's swaps."""
    kin, held_indices = kinematics
    context, s, moving = safety_map.context, settings, motion or {}

    def parts(name: str, of) -> tuple[tuple, float]:
        speed, growth = moving.get(name, (0.0, 0.0))
        return (tuple(Grown(p, growth) for p in of) if growth > 0.0 else tuple(of)), speed

    obstacles = [Obstacle(o.name, *parts(o.name, o.parts)) for o in safety_map.objects]
    regions = (
        [ForbiddenRegion(r.obj, r.relation, *parts(r.obj, r.parts)) for r in safety_map.regions]
        if semantic
        else []
    )
    caution = frozenset(context.caution) if semantic else frozenset()
    return build_constraints(
        kin,
        held_indices,
        obstacles,
        regions,
        caution,
        s.gains,
        s.margin,
        moving_kind=motion is not None,
        envelopes=envelopes,
    )


def filter_from_map(
    safety_map: SafetyMap,
    robot: RobotSpec | None = None,
    mode: str = "semantic",
    rate_hz: float = 45.0,
    settings: FilterSettings | None = None,
    kinematics: tuple[Kinematics, list[int]] | None = None,
    motion: dict[str, tuple[float, float]] | None = None,
) -> SafetyFilter:
    """The filter of ``mode`` ("geometric" or "semantic"; module doc) for ``robot`` (default:
    the FR3) at ``rate_hz`` [Hz].

    ``kinematics`` (the arm with the held object's spheres, and their indices) may be passed
    to share one model with a simulation; by default it is built from the map's held object.
    ``motion``: moving objects (``constraints_from_map``; a live map's, ``live_filter``).
    """
    if mode not in MODES:
        raise UnknownNameError("mode", mode, MODES)
    if mode == "none":
        raise InvalidInputError(
            "mode 'none' has no filter: send the nominal command as it is (CertifiedLoop, "
            "Simulation and SceneSetup.make_filter take or give None for it)"
        )
    s = settings or FilterSettings()
    held = safety_map.held
    if kinematics is None:
        kinematics = kinematics_holding(
            robot or fr3_spec(), held.shape if held else None, held.size if held else ()
        )
    kin, _ = kinematics
    semantic = mode == "semantic" and held is not None
    constraints = constraints_from_map(safety_map, kinematics, semantic, s, motion)
    fixed_spheres.report(constraints.fixed_overlaps)
    rotation = s.rotation if semantic and safety_map.context.rotation == "constrained" else None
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
