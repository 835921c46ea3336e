"""Checks every environment's tests share (DESIGN §3)."""

from typing import Any

import gymnasium as gym
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env


def assert_passes_env_checkers(env_id: str, env_class: type, kwargs: dict[str, Any]) -> None:
    """Gymnasium's check_env on the registered env and SB3's check_env on the class."""
    env = gym.make(env_id, **kwargs)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env_class(**kwargs), warn=True)


def assert_vector_matches_singles(vec: Any, singles: list, seed: int, actions: Any, steps: int) -> int:
    """Sub-env i of `vec` reset with seed+i equals single env i step by step, across
    autoresets (observations, rewards, truncations, episode metrics). `actions(rng)` draws a
    batch of actions. Returns the number of episode ends seen."""
    import numpy as np

    obs, _ = vec.reset(seed=seed)
    for i, env in enumerate(singles):
        np.testing.assert_array_equal(obs[i], env.reset(seed=seed + i)[0])
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(steps):
        action = actions(rng)
        obs, reward, terminated, truncated, info = vec.step(action)
        for i, env in enumerate(singles):
            o, r, te, tr, inf = env.step(action[i])
            if te or tr:
                ends += 1
                for key, value in inf["episode_metrics"].items():
                    np.testing.assert_equal(info["final_info"]["episode_metrics"][key][i], value)
                o, _ = env.reset()
            np.testing.assert_array_equal(obs[i], o)
            assert reward[i] == r and terminated[i] == te and truncated[i] == tr
    return ends
