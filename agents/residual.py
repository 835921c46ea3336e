"""Residual agents: a learned correction added to a baseline's action (docs/design.md#agents-and-command-line-tools).

Residual RL on top of a strong model-based controller: the env receives
clip(a_base + scale · a_agent, −1, 1), where a_base is the baseline's action for the same
observation, and the agent observes the env's observation with a_base appended (it sees what
it corrects). With a zero correction the residual agent *is* the baseline.

Training runs the agent on `ResidualVectorEnv` (the baseline inside the env loop, batched,
its states cleared on autoreset); scoring runs `ResidualController` (agent and baseline as
one controller) on the plain env, so the scoreboard's loop and episodes are unchanged.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces

from agents.cli import CliError, load_run_config
from baselines import baseline_names, make_baseline


@dataclass(frozen=True)
class ResidualSpec:
    """Which baseline the agent corrects and the correction's range (a fraction of ±1)."""

    baseline: str
    scale: float

    def check(self, env_id: str) -> None:
        if self.baseline not in baseline_names(env_id):
            raise ValueError(
                f"residual baseline {self.baseline!r} is not a baseline of {env_id}; "
                f"choose from {baseline_names(env_id)}"
            )
        if not 0.0 < self.scale <= 2.0:
            raise ValueError(f"residual scale {self.scale!r} is invalid: expected a number in (0, 2]")


def augmented_space(space: spaces.Box, n_actions: int) -> spaces.Box:
    """The observation space with the baseline's action (in [−1, 1]) appended."""
    low = np.concatenate([space.low, -np.ones(n_actions, dtype=space.dtype)])
    high = np.concatenate([space.high, np.ones(n_actions, dtype=space.dtype)])
    return spaces.Box(low, high, dtype=space.dtype)


def combine(base: np.ndarray, correction: np.ndarray, scale: float) -> np.ndarray:
    return np.clip(base + scale * np.asarray(correction, dtype=np.float64).reshape(base.shape), -1.0, 1.0)


class ResidualVectorEnv:
    """A native vector env whose actions are corrections to `spec.baseline`'s actions.

    Same interface as the wrapped env (same-step autoreset, `final_obs`, `final_info`). The
    terminal observation of a finished episode carries the baseline action of its last step
    (the baseline is not stepped on it: its states would advance twice).
    """

    def __init__(self, vector_env: Any, env_id: str, spec: ResidualSpec):
        spec.check(env_id)
        self.env = vector_env
        self.spec = spec
        self.baseline = make_baseline(env_id, spec.baseline, vector_env)
        self.num_envs = vector_env.num_envs
        self.metadata = vector_env.metadata
        self.render_mode = vector_env.render_mode
        self.single_action_space = vector_env.single_action_space
        self.single_observation_space = augmented_space(
            vector_env.single_observation_space, self.single_action_space.shape[0]
        )
        self.base = np.zeros((self.num_envs,) + self.single_action_space.shape)

    @property
    def unwrapped(self) -> Any:
        return self.env.unwrapped

    def _observe(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        self.base = np.asarray(self.baseline.act(obs, info), dtype=np.float64).reshape(self.base.shape)
        return np.concatenate([obs, self.base.astype(obs.dtype)], axis=1)

    def reset(self, *, seed: Any = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        obs, info = self.env.reset(seed=seed, options=options)
        self.baseline.reset(self.num_envs, None if seed is None or not np.isscalar(seed) else int(seed))
        return self._observe(obs, info), info

    def step(self, correction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        last_base = self.base
        obs, reward, terminated, truncated, info = self.env.step(combine(last_base, correction, self.spec.scale))
        done = terminated | truncated
        if done.any():
            final = info["final_obs"].copy()
            for i in np.flatnonzero(done):
                final[i] = np.concatenate([final[i], last_base[i].astype(final[i].dtype)])
            info["final_obs"] = final
            self.baseline.episode_done(done)
        return self._observe(obs, info), reward, terminated, truncated, info

    def render(self) -> Any:
        return self.env.render()

    def close(self) -> None:
        self.env.close()


class ResidualController:
    """A trained residual agent and its baseline as one controller (`baselines.base`)."""

    privileged = False

    def __init__(self, name: str, agent: Any, baseline: Any, scale: float):
        self.name, self.agent, self.baseline, self.scale = name, agent, baseline, scale

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.baseline.reset(num_envs, seed)
        self.agent.reset(num_envs, seed)

    def episode_done(self, done: np.ndarray) -> None:
        self.baseline.episode_done(done)
        self.agent.episode_done(done)

    def episode_metrics(self, done: np.ndarray) -> dict[str, np.ndarray]:
        """The baseline's own end-of-episode report (an adaptive law's estimates), if any."""
        report = getattr(self.baseline, "episode_metrics", None)
        return report(done) if report is not None else {}

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        base = np.asarray(self.baseline.act(obs, info), dtype=np.float64).reshape(obs.shape[0], -1)
        correction = self.agent.act(np.concatenate([obs, base.astype(obs.dtype)], axis=1), info)
        return combine(base, correction, self.scale)


def run_config_path(path: str | os.PathLike) -> Path:
    """The config.yml of a run folder, given the folder or a model file in it."""
    folder = Path(path)
    return (folder if folder.is_dir() else folder.parent) / "config.yml"


def run_config(path: str | os.PathLike) -> dict[str, Any]:
    """The config.yml train.py wrote in a run folder (given the folder or a model file in
    it); empty for a model without a run folder. CliError, one line naming the file, if it is
    not valid YAML or not a mapping."""
    config = run_config_path(path)
    return load_run_config(config, "run configuration") if config.is_file() else {}


def residual_spec_of(residual: Any, source: str) -> ResidualSpec | None:
    """A `residual` entry as train.py records it ({baseline: name, scale: number}; null for a
    plain agent) as a spec. CliError naming `source` if it is incomplete: a run would
    otherwise be continued or scored as something it is not."""
    if not residual:
        return None
    if not isinstance(residual, dict):
        raise CliError(f"{source}: residual must be a mapping of baseline and scale, got {residual!r}")
    baseline, scale = residual.get("baseline"), residual.get("scale")
    if not isinstance(baseline, str):
        raise CliError(f"{source}: residual needs a baseline name, got baseline {baseline!r}")
    if isinstance(scale, bool) or not isinstance(scale, (int, float)):  # YAML's true is no scale
        raise CliError(f"{source}: residual needs a numeric scale, got scale {scale!r}")
    return ResidualSpec(baseline, float(scale))


def residual_of_run(path: str | os.PathLike) -> ResidualSpec | None:
    """The residual spec recorded in a run's config.yml; None for a plain agent or a model
    without a run folder. CliError, one line naming the file, if it is malformed."""
    return residual_spec_of(run_config(path).get("residual"), str(run_config_path(path)))
