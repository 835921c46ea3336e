"""Checks every environment's tests share (docs/design.md#task-contract)."""

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env


def assert_passes_env_checkers(env_id: str, env_class: type, kwargs: dict[str, Any]) -> None:
    """Gymnasium's check_env on the registered env and SB3's check_env on the class."""
    env = gym.make(env_id, **kwargs)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env_class(**kwargs), warn=True)


def assert_vector_matches_singles(vec: Any, singles: list, seed: int, actions: Any, steps: int) -> int:
    """Sub-env i of `vec` reset with seed+i equals single env i step by step, across
    autoresets: observations, rewards, terminations and truncations, every info key (the
    reset info, each step's info, the finished rows' `final_info` with its episode metrics and
    `final_obs`) and the `_key` masks. `actions(rng)` draws a batch of actions. Returns the
    number of episode ends seen."""
    obs, info = vec.reset(seed=seed)
    for i, env in enumerate(singles):
        single_obs, single_info = env.reset(seed=seed + i)
        np.testing.assert_array_equal(obs[i], single_obs)
        _assert_info_row(info, single_info, i)
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(steps):
        action = actions(rng)
        obs, reward, terminated, truncated, info = vec.step(action)
        for i, env in enumerate(singles):
            o, r, te, tr, inf = env.step(action[i])
            assert reward[i] == r and terminated[i] == te and truncated[i] == tr
            if te or tr:
                ends += 1
                np.testing.assert_array_equal(info["final_obs"][i], o)
                final = info["final_info"]
                for key, value in inf["episode_metrics"].items():
                    np.testing.assert_equal(final["episode_metrics"][key][i], value)
                _assert_info_row({k: v for k, v in final.items() if k != "episode_metrics"}, inf, i)
                o, inf = env.reset()  # the vector env's top level holds the new episode's reset info
            _assert_info_row(info, {k: v for k, v in inf.items() if k != "episode_metrics"}, i)
            np.testing.assert_array_equal(obs[i], o)
    return ends


def _assert_info_row(batched: dict, single: dict, i: int) -> None:
    """Row i of a vector info (masked in) equals a single env's info, key by key."""
    import numpy as np

    for key, value in single.items():
        if key == "episode_metrics":
            continue
        assert batched["_" + key][i], f"info[{key!r}] not masked in for row {i}"
        np.testing.assert_array_equal(batched[key][i], value, err_msg=f"info[{key!r}] row {i}")


def random_action_trace(vec: Any, steps: int, seed: int, amplitude: float) -> list:
    """The first observation and each step's (obs, reward, terminated, truncated) of `vec` reset with `seed` under
    uniform random actions in ±`amplitude` (a fixed stream): two envs that must behave alike give equal traces."""
    obs, _ = vec.reset(seed=seed)
    rng = np.random.default_rng(0)
    out = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = vec.step(rng.uniform(-amplitude, amplitude, vec.action_space.shape))
        out += [obs, reward, terminated, truncated]
    return out
