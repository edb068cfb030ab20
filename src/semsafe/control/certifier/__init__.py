"""The safety filter: certify a joint-velocity command against every barrier at control rate.

``safety_filter`` orchestrates a step (validate -> kinematics -> rows -> reduce -> solve ->
check -> result); ``input_check`` validates, ``filter_problem`` builds the QP at a state
(``qp_setup``: cost and bounds; ``rotation_cost``: the soft pose constraint), ``compiled_step``
is the common step in one compiled call, ``certification`` turns a solution into a
``FilterResult`` (``filter_result``), ``loop_state`` carries what lasts between steps,
``recovery`` and ``escape_route`` lead out of violated regions, and ``map_filter`` builds the
filter of a mode from a safety map and a robot.
"""

from semsafe.control.certifier.filter_result import FilterResult, FilterStatus
from semsafe.control.certifier.map_filter import MODES, FilterSettings, filter_from_map
from semsafe.control.certifier.rotation_cost import RotationCost
from semsafe.control.certifier.safety_filter import SafetyFilter

__all__ = [
    "MODES",
    "FilterResult",
    "FilterSettings",
    "FilterStatus",
    "RotationCost",
    "SafetyFilter",
    "filter_from_map",
]
