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
