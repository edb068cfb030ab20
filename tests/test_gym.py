"""The Gymnasium environment and the safety filter wrapper (issue 18)."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

from semsafe.gym import SafetyFilterWrapper, SemsafeEnv, env_ids
from semsafe.sim.scenes import SCENE_DIR

SCENE = str(SCENE_DIR / "laptop_books_cup_of_water.yaml")
OVER_THE_LAPTOP = np.array([0.52, 0.25, 0.35])


def test_every_shipped_scene_is_registered_and_the_environment_passes_check_env():
    assert "semsafe/Laptop-Books-Cup-Of-Water-v0" in env_ids() and len(env_ids()) >= 9
    env = gym.make("semsafe/Laptop-Books-Cup-Of-Water-v0", barriers=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # unbounded Box observations are intended
        check_env(env.unwrapped)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs) and info["violations"]["semantic"] == 0


def towards(env: SemsafeEnv, target: np.ndarray) -> np.ndarray:
    """A greedy 'policy': the twist action that carries the held object to ``target``."""
    gap = target - env._held_centre()
    return np.concatenate([np.clip(gap / 0.1, -1, 1), np.zeros(3)])


def run(mode: str, steps: int = 160) -> tuple[int, list[dict]]:
    env = SafetyFilterWrapper(SemsafeEnv(SCENE, place_target=OVER_THE_LAPTOP), mode)
    env.reset(seed=0)
    violating, infos = 0, []
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(towards(env.unwrapped, OVER_THE_LAPTOP))
        violating += info["violations"]["semantic"]
        infos.append(info)
        if terminated or truncated:
            break
    return violating, infos


def test_the_wrapper_applies_the_filters_certified_actions_and_keeps_the_policy_out():
    violating, infos = run("semantic")
    assert violating == 0
    assert all(np.allclose(i["u_applied"], i["u_certified"]) for i in infos)
    assert any(not np.allclose(i["u_certified"], i["u_nominal"]) for i in infos)  # it did intervene
    assert not infos[-1]["is_success"]  # the target is over the laptop: never reached
    unfiltered, _ = run("none")
    assert unfiltered > 0  # the same policy without the filter carries the cup over the laptop


def test_the_certified_action_is_what_a_fresh_filter_gives():
    env = SafetyFilterWrapper(SemsafeEnv(SCENE, place_target=OVER_THE_LAPTOP), "semantic")
    env.reset(seed=0)
    inner = env.unwrapped
    action = towards(inner, OVER_THE_LAPTOP)
    q, u_nominal = inner.q, inner.joint_command(action)
    fresh = inner.setup.make_filter("semantic", inner.rate_hz)
    fresh.latch_orientation(q)
    expected = fresh.step(q, u_nominal).u_cert
    _, _, _, _, info = env.step(action)
    assert np.allclose(info["u_certified"], expected) and np.allclose(info["u_applied"], expected)


def test_a_safe_target_is_reached():
    safe = np.array([0.40, -0.02, 0.40])
    env = SafetyFilterWrapper(SemsafeEnv(SCENE, place_target=safe), "semantic")
    env.reset(seed=0)
    for _ in range(300):
        _, reward, terminated, truncated, info = env.step(towards(env.unwrapped, safe))
        if terminated or truncated:
            break
    assert info["is_success"] and terminated and reward > 0
