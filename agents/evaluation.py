"""One evaluation loop for every controller (baselines and agents alike).

`rollout` runs one episode per sub-env of a native vector env, seeded seed, seed+1, …, so two
controllers evaluated with the same seed face identical episodes (same surfaces, patches,
start speeds and sensor noise). It returns the env's reward-independent episode metrics (plus any a
controller reports itself through an optional `episode_metrics(done)`, e.g. an adaptive law's
final estimates) and, optionally, per-step traces for plots.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from baselines.base import Controller


@dataclass
class RolloutResult:
    metrics: dict[str, np.ndarray]  # metric name → (episodes,)
    returns: np.ndarray  # (episodes,)
    traces: dict[str, np.ndarray] = field(default_factory=dict)  # name → (steps, episodes, ...)


def rollout(
    vec_env: Any,
    controller: Controller,
    seed: int | Sequence[int],
    record: bool = False,
    max_steps: int = 1_000_000,
    episodes_done: Callable[[int], None] | None = None,
) -> RolloutResult:
    """Run every sub-env of `vec_env` for exactly one episode under `controller`;
    `episodes_done(k)` is told each time k more episodes have ended (a progress bar). Rows are
    seeded seed, seed+1, …, or one seed each from a sequence (equal seeds: the same episode side by
    side in one batch, as a per-row controller compares controllers at one batch's cost)."""
    n = vec_env.num_envs
    seeds = int(seed) if np.ndim(seed) == 0 else [int(s) for s in seed]
    obs, info = vec_env.reset(seed=seeds)
    controller.reset(n, seeds if isinstance(seeds, int) else seeds[0])
    finished = np.zeros(n, dtype=bool)
    returns = np.zeros(n)
    metrics: dict[str, np.ndarray] = {}
    traces: dict[str, list[np.ndarray]] = {}
    for _ in range(max_steps):
        action = np.asarray(controller.act(obs, info), dtype=np.float64)
        if record:
            _record(traces, vec_env, obs, action)
        obs, reward, terminated, truncated, info = vec_env.step(action)
        returns += np.where(finished, 0.0, reward)
        done = (terminated | truncated) & ~finished
        if done.any():
            final = dict(info["final_info"]["episode_metrics"])
            # A controller may report its own end-of-episode values (an adaptive law's
            # estimates), before its states are cleared for the next episode.
            final.update(getattr(controller, "episode_metrics", lambda d: {})(done))
            for key, value in final.items():
                if not key.startswith("_"):
                    metrics.setdefault(key, np.full(n, np.nan))[done] = np.asarray(value)[done]
            finished |= done
            controller.episode_done(done)
            if episodes_done is not None:
                episodes_done(int(done.sum()))
        if finished.all():
            break
    else:
        raise RuntimeError(f"episodes did not end within {max_steps} steps")
    return RolloutResult(metrics, returns, {k: np.stack(v) for k, v in traces.items()})


def _record(traces: dict[str, list[np.ndarray]], vec_env: Any, obs: np.ndarray, action: np.ndarray) -> None:
    """Physical signals of every sub-env before the step (read from the task's state)."""
    for key, value in vec_env.unwrapped.trace_signals().items():
        traces.setdefault(key, []).append(value)
    traces.setdefault("action", []).append(action.copy())
