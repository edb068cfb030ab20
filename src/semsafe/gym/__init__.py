"""Gymnasium environments of semsafe's scenes (``pip install 'semsafe[gym]'``).

Importing ``semsafe.gym`` registers one environment per shipped scene, ``semsafe/<Scene>-v0``
with the words of the scene's name capitalised and joined by hyphens
(``semsafe/Kitchen-Microwave-v0``, ``semsafe/Laptop-Books-Cup-Of-Water-v0``); ``gymnasium.make``
takes ``SemsafeEnv``'s keyword arguments. ``SafetyFilterWrapper`` certifies any policy's
actions.
"""

from __future__ import annotations

import gymnasium as gym

from semsafe.gym.env import SemsafeEnv
from semsafe.gym.safety_filter_wrapper import SafetyFilterWrapper
from semsafe.sim.scenes import shipped_scenes

__all__ = ["SafetyFilterWrapper", "SemsafeEnv", "env_ids"]


def _env_id(stem: str) -> str:
    return "semsafe/" + "-".join(w.capitalize() for w in stem.split("_")) + "-v0"


def env_ids() -> dict[str, str]:
    """Registered id -> scene file, for every shipped scene."""
    return {_env_id(p.stem): str(p) for p in shipped_scenes()}


for _id, _path in env_ids().items():
    if _id not in gym.registry:
        gym.register(id=_id, entry_point="semsafe.gym.env:SemsafeEnv", kwargs={"scene": _path})
