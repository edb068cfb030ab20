"""semsafe: a semantic safety filter for robot manipulators.

The main entry points, loaded on first use (importing ``semsafe`` imports nothing heavy and
changes nothing: no environment variable, no library setting); everything else lives in the
stage packages (``world``, ``perception``, ``reasoning``, ``geometry``, ``robots``, ``control``,
``sim``, ``viz``, ``cli``) and in ``pipeline`` (frames -> safety map). Offscreen rendering
needs ``MUJOCO_GL=egl`` on a headless machine, set before MuJoCo is imported (the ``semsafe``
command sets it for itself).
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "FilterResult": "semsafe.control.certifier.safety_filter",
    "FilterStatus": "semsafe.control.certifier.safety_filter",
    "Kinematics": "semsafe.robots.kinematics",
    "SafetyFilter": "semsafe.control.certifier.safety_filter",
    "SafetyMap": "semsafe.world.safety_map",
    "SceneSetup": "semsafe.sim.scene_setup",
    "SemanticContext": "semsafe.world.semantic_context",
    "SemsafeError": "semsafe.exceptions",
    "Superquadric": "semsafe.geometry.shapes.superquadric",
    "filter_from_map": "semsafe.control.certifier.map_filter",
    "fr3_spec": "semsafe.robots.fr3",
    "load_context": "semsafe.world.semantic_context",
    "load_safety_map": "semsafe.world.safety_map",
    "load_scene": "semsafe.world.scene",
    "make_reasoner": "semsafe.reasoning.backends",
}
__all__ = sorted(_EXPORTS)
__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'semsafe' has no attribute {name!r}")
    value = getattr(importlib.import_module(_EXPORTS[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return [*globals(), *__all__]
