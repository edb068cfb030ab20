"""semsafe: a semantic safety filter for robot manipulators.

The main entry points; everything else lives in the stage packages (``world``, ``perception``,
``reasoning``, ``geometry``, ``robots``, ``control``, ``sim``, ``viz``, ``cli``) and in
``pipeline`` (frames -> safety map).
"""

import os

# Offscreen rendering (``semsafe render``, pictures) needs MuJoCo's GL backend chosen before
# mujoco is imported; EGL works headless. A value the user set wins.
os.environ.setdefault("MUJOCO_GL", "egl")

from semsafe.control.map_filter import filter_from_map
from semsafe.control.safety_filter import FilterResult, FilterStatus, SafetyFilter
from semsafe.exceptions import SemsafeError
from semsafe.geometry.superquadric import Superquadric
from semsafe.reasoning.backends import make_reasoner
from semsafe.robots.fr3 import fr3_spec
from semsafe.robots.kinematics import Kinematics
from semsafe.sim.scene_setup import SceneSetup
from semsafe.world.safety_map import SafetyMap, load_safety_map
from semsafe.world.scene import load_scene
from semsafe.world.semantic_context import SemanticContext, load_context

__all__ = [
    "FilterResult",
    "FilterStatus",
    "Kinematics",
    "SafetyFilter",
    "SafetyMap",
    "SceneSetup",
    "SemanticContext",
    "SemsafeError",
    "Superquadric",
    "filter_from_map",
    "fr3_spec",
    "load_context",
    "load_safety_map",
    "load_scene",
    "make_reasoner",
]
__version__ = "0.1.0"
