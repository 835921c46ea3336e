"""Curricula: training stages with their own env keywords, ending on the run's own task.

A hyperparameter entry may list stages, each trained for a number of timesteps on the run's env
keywords with the stage's keywords laid over them; after the last stage the run trains on its own
keywords (the task it is evaluated and scored on) to its end:

    chassis/MinimumTime-v0:
      env_kwargs: {action_mode: slip_target}
      curriculum:
        - {timesteps: 2000000, env_kwargs: {x_final: [15.0, 20.0], patch_probability: 0.0}}
        - {timesteps: 2000000, env_kwargs: {x_final: [15.0, 30.0]}}

Every stage's env is built and reset before training starts (a bad keyword fails at once, with the
stage named) and must have the run's observation and action spaces. At a stage change, at the start
of a collection, the training env is replaced below its wrappers: the observation statistics of
VecNormalize carry over, the running episodes end (the policy starts new ones from the stage's
reset; an off-policy agent's replay buffer marks their last transitions as truncated), and SB3's last
observation is replaced by that reset's. A resumed run continues in the
stage its timesteps are in. The periodic evaluations and the final scoreboard use the run's own
keywords throughout.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

#: Training-env seed offset per stage (env i in stage k: seed + k·stride + i), below train.py's
#: offset per resume so that stages and resumes draw different episodes.
STAGE_SEED_STRIDE = 10_000
MAX_STAGES = 9


class CurriculumError(ValueError):
    """A `curriculum` entry that cannot be used."""


@dataclass(frozen=True)
class Stage:
    """Train on the run's env keywords with `env_kwargs` laid over them until `until` timesteps."""

    until: int
    env_kwargs: dict[str, Any]


def parse_curriculum(value: Any) -> tuple[Stage, ...]:
    """The stages of an entry's `curriculum` value (None or a list of {timesteps, env_kwargs})."""
    if value is None:
        return ()
    if not isinstance(value, list) or not 1 <= len(value) <= MAX_STAGES:
        raise CurriculumError(f"curriculum must be a list of 1 to {MAX_STAGES} stages, got {value!r}")
    stages, until = [], 0
    for k, stage in enumerate(value):
        if not isinstance(stage, dict) or set(stage) != {"timesteps", "env_kwargs"}:
            raise CurriculumError(
                f"curriculum stage {k} must have exactly the keys timesteps and env_kwargs: {stage!r}"
            )
        timesteps, env_kwargs = stage["timesteps"], stage["env_kwargs"]
        if isinstance(timesteps, bool) or not isinstance(timesteps, (int, float)) or not 1 <= timesteps < 1e13:
            raise CurriculumError(f"curriculum stage {k}: timesteps must be a positive count, got {timesteps!r}")
        if not isinstance(env_kwargs, dict) or not env_kwargs:
            raise CurriculumError(f"curriculum stage {k}: env_kwargs must be a non-empty mapping, got {env_kwargs!r}")
        until += int(timesteps)
        stages.append(Stage(until, dict(env_kwargs)))
    return tuple(stages)


def stage_at(stages: tuple[Stage, ...], timesteps: int) -> int:
    """Index of the stage that trains at `timesteps`; len(stages) once past them all (the run's own task)."""
    return next((k for k, stage in enumerate(stages) if timesteps < stage.until), len(stages))


def stage_kwargs(stages: tuple[Stage, ...], index: int, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The env keywords of stage `index`: the run's, with the stage's laid over them."""
    return {**env_kwargs, **stages[index].env_kwargs} if index < len(stages) else dict(env_kwargs)


def curriculum_callback(stages: tuple[Stage, ...], venv: Any, make_stage: Callable[[int], Any], first: int) -> Any:
    """The SB3 callback that keeps the training env on the stage of the model's timesteps.
    `venv`: the model's env, whose wrappers stay; `make_stage(k)`: stage k's native vector env
    and its seed; `first`: the stage the training env was built for."""
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import unwrap_vec_normalize

    from agents.vec_env import SB3VecEnv

    adapter = venv
    while not isinstance(adapter, SB3VecEnv):
        adapter = adapter.venv

    class Curriculum(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.stage = first

        def _on_training_start(self) -> None:  # a resumed run may start in any stage
            self._switch_if_due()

        def _on_rollout_start(self) -> None:
            self._switch_if_due()

        def _on_step(self) -> bool:
            return True

        def _switch_if_due(self) -> None:
            due = stage_at(stages, self.model.num_timesteps)
            if due == self.stage:
                return
            vector_env, seed = make_stage(due)
            buffer = getattr(self.model, "replay_buffer", None)
            if buffer is not None and (buffer.pos > 0 or buffer.full):
                # The running episodes end here: n-step returns must not run on into the new stage's.
                buffer.timeouts[(buffer.pos - 1) % buffer.buffer_size] = True
            adapter.vector_env.close()
            adapter.vector_env = vector_env
            adapter.seed(seed)
            self.stage = due
            self.model._last_obs = venv.reset()
            self.model._last_episode_starts = np.ones(venv.num_envs, dtype=bool)
            stats = unwrap_vec_normalize(venv)
            if stats is not None:  # as SB3's own reset at the start of learn()
                self.model._last_original_obs = stats.get_original_obs()
            self.logger.record("train/curriculum_stage", due)

    return Curriculum()
