import os
import sys
from pathlib import Path

# tools/ is not an installed package: tests import its scripts from the checkout, as
# `python -m tools.x` run from the repository root does (also under a bare `pytest`).
ROOT = str(Path(__file__).resolve().parents[1])
if ROOT not in sys.path:
    sys.path.append(ROOT)

os.environ.setdefault("SDL_VIDEODRIVER", "offscreen")  # highway-env renders black frames under "dummy"
os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

import envs  # noqa: E402,F401  (registers the environments)

# Property-based tests: derandomized and short in CI, longer locally, "long" on request
# (HYPOTHESIS_PROFILE=long).
settings.register_profile("ci", derandomize=True, max_examples=12, deadline=None, print_blob=True)
settings.register_profile("dev", max_examples=20, deadline=None)
settings.register_profile("long", max_examples=400, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))


class _SideBySide:
    """Controllers in one batch, each on its own block of `rows` rows: the env's per-step cost is paid
    once for all of them (a 10 kHz StickSlip-v0 episode costs as much for four rows as for one)."""

    name = "side_by_side"

    def __init__(self, parts: list, rows: int):
        self.parts, self.rows = parts, rows
        self.privileged = any(part.privileged for part in parts)

    def _block(self, k: int) -> slice:
        return slice(k * self.rows, (k + 1) * self.rows)

    def _rows_of(self, value, block: slice):
        if isinstance(value, dict):
            return {key: self._rows_of(item, block) for key, item in value.items()}
        is_batch = isinstance(value, np.ndarray) and value.ndim > 0 and len(value) == self.rows * len(self.parts)
        return value[block] if is_batch else value

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        for part in self.parts:
            part.reset(self.rows, seed)

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        blocks = [self._block(k) for k in range(len(self.parts))]
        return np.concatenate([part.act(obs[b], self._rows_of(info, b)) for part, b in zip(self.parts, blocks)])

    def episode_done(self, done: np.ndarray) -> None:
        for k, part in enumerate(self.parts):
            part.episode_done(done[self._block(k)])

    def episode_metrics(self, done: np.ndarray) -> dict[str, np.ndarray]:
        merged: dict[str, np.ndarray] = {}
        for k, part in enumerate(self.parts):
            own = getattr(part, "episode_metrics", lambda d: {})(done[self._block(k)])
            for key, value in own.items():
                merged.setdefault(key, np.full(len(done), np.nan))[self._block(k)] = value
        return merged


def rollout_side_by_side(env_id: str, controllers, seeds: list[int], **env_kwargs) -> dict[str, dict]:
    """`controllers` (baseline names, or name → a baseline's name or a factory of a controller from a vector
    env) on the episodes of `seeds`, all in one batch: name → its rows' episode metrics (the same episodes for
    every controller)."""
    import gymnasium as gym

    from agents.evaluation import rollout
    from baselines import make_baseline

    def make(num_envs: int):
        return gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **env_kwargs)

    def build(spec, vec):
        return make_baseline(env_id, spec, vec) if isinstance(spec, str) else spec(vec)

    specs = controllers if isinstance(controllers, dict) else {name: name for name in controllers}
    rows = len(seeds)
    block_env = make(rows)
    parts = [build(spec, block_env) for spec in specs.values()]
    metrics = rollout(make(rows * len(parts)), _SideBySide(parts, rows), seed=list(seeds) * len(parts)).metrics
    return {
        name: {key: value[k * rows : (k + 1) * rows] for key, value in metrics.items()} for k, name in enumerate(specs)
    }


@pytest.fixture(scope="session")
def side_by_side():
    """`rollout_side_by_side`: several controllers on the same episodes at one batch's cost."""
    return rollout_side_by_side
