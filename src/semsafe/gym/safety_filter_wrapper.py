"""SafetyFilterWrapper: certify any policy's actions before a ``SemsafeEnv`` applies them.

The wrapped environment's action (a twist or joint velocities) becomes the nominal joint
velocity (``SemsafeEnv.joint_command``), the safety filter of ``mode`` (built from the
scene's safety map alone, at the environment's rate) certifies it, and the certified one is
applied (``SemsafeEnv.step_joint``). ``info`` gains ``filter_status`` (``FilterStatus``
value), ``u_nominal`` and ``u_certified`` [rad/s]. ``mode="none"`` passes actions through.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from semsafe.gym.env import SemsafeEnv


class SafetyFilterWrapper(gym.Wrapper):
    """A Gymnasium wrapper that puts the safety filter between a policy and the arm."""

    def __init__(self, env: gym.Env, mode: str = "semantic") -> None:
        super().__init__(env)
        inner = env.unwrapped
        if not isinstance(inner, SemsafeEnv):
            raise TypeError("SafetyFilterWrapper wraps a SemsafeEnv")
        self.mode = mode
        self.filter = inner.setup.make_filter(mode, inner.rate_hz)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        if self.filter is not None:
            self.filter.latch_orientation(self.env.unwrapped.q)
            self.filter.recovery.reset()
        return obs, info

    def step(self, action: np.ndarray):
        inner: SemsafeEnv = self.env.unwrapped
        u_nominal = inner.joint_command(action)
        if self.filter is None:
            obs, reward, terminated, truncated, info = inner.step_joint(u_nominal)
            return (
                obs,
                reward,
                terminated,
                truncated,
                {**info, "filter_status": "none", "u_nominal": u_nominal, "u_certified": u_nominal},
            )
        result = self.filter.step(inner.q, u_nominal)
        obs, reward, terminated, truncated, info = inner.step_joint(result.u_cert)
        info = {
            **info,
            "filter_status": result.status.value,
            "u_nominal": u_nominal,
            "u_certified": result.u_cert,
        }
        return obs, reward, terminated, truncated, info
