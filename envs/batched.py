"""The single env and the native vector env around one batched task (docs/design.md#single-env-and-native-vector-env).

Every environment is a *task* (`envs.task.Task`): batched numpy logic over N rows (physics state,
scenario draws, sensors, reward, metrics). The single env is a batch of one; the vector env is a
batch of N with same-step autoreset. Both classes here are thin: they validate actions, seed rows
and lay out `info` the way Gymnasium does. An env's public data (its car, rig or tractor) is a
read-only attribute named for what it is (`envs.task.public_data`).
"""

from __future__ import annotations

from typing import Any, Callable

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from envs.task import ObservationLayout


def check_action(action: Any, shape: tuple[int, ...]) -> np.ndarray:
    """The action as a float array of exactly `shape` (lists of that shape are fine);
    ValueError on any other shape, a non-real dtype (complex, bool, object), NaN or inf."""
    try:
        array = np.asarray(action)
    except ValueError:  # a ragged nested list
        raise ValueError(f"action is not a rectangular array of shape {shape}: {action!r}") from None
    if not (np.issubdtype(array.dtype, np.integer) or np.issubdtype(array.dtype, np.floating)):
        raise ValueError(f"action has dtype {array.dtype}, expected real numbers (float or int)")
    if array.shape != shape:
        raise ValueError(f"action has shape {array.shape}, expected exactly {shape}")
    array = array.astype(np.float64, copy=False)
    if not np.all(np.isfinite(array)):
        raise ValueError(f"action contains NaN or inf: {array}")
    return array


#: Seeds are integers in [0, SEED_LIMIT): what numpy's SeedSequence and our uint64 streams take.
SEED_LIMIT = 2**64


def check_seed(seed: Any, name: str = "seed") -> int | None:
    """None, or a non-negative integer below 2**64 (Python or numpy integer) as an int."""
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"{name}={seed!r} is invalid: expected None or an integer in [0, 2**64)")
    if not 0 <= int(seed) < SEED_LIMIT:
        raise ValueError(f"{name}={seed!r} is invalid: expected None or an integer in [0, 2**64)")
    return int(seed)


def check_options(options: dict | None, allowed: tuple[str, ...]) -> dict:
    """`options` as a dict; ValueError naming any key the env does not support."""
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise ValueError(f"options={options!r} is invalid: expected None or a dict")
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        supported = f"supported: {list(allowed)}" if allowed else "this env supports no reset options"
        raise ValueError(f"reset options {unknown} are not supported ({supported})")
    return options


def with_masks(values: dict[str, Any], mask: np.ndarray, skip_masks: bool = False) -> dict[str, Any]:
    """Gymnasium's vector-info layout: every key k gets a boolean row mask "_k"."""
    out: dict[str, Any] = {}
    for key, value in values.items():
        if key.startswith("_"):
            if not skip_masks:
                out[key] = value
            continue
        out[key], out["_" + key] = value, mask.copy()
    return out


def _row(value: np.ndarray) -> Any:
    """Row 0 of a batched info value: a float for (N,) arrays, an array copy otherwise."""
    return float(value[0]) if value.ndim == 1 else value[0].copy()


class _TaskOwner:
    """What the single and the vector env share: configuration, the batched task, car data."""

    task: Any
    make_task: Callable[[int, dict[str, Any]], Any]

    def _build(self, num_envs: int, render_mode: str | None, kwargs: dict[str, Any]) -> None:
        modes = type(self).metadata["render_modes"]
        if render_mode is not None and render_mode not in modes:
            raise ValueError(f"render_mode={render_mode!r} is invalid: expected None or one of {modes}")
        self.task = type(self).make_task(num_envs, kwargs)
        self.config = self.task.config
        self.render_mode = render_mode

    @property
    def observation_layout(self) -> ObservationLayout:
        """The observation's blocks (names, widths, scalings, bounds); `decode(obs)` reads a batch of
        observations back in physical units by name."""
        return self.task.observation_layout

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return self.task.dt

    @property
    def primary_metric(self) -> tuple[str, float]:
        """(episode metric, +1 if higher is better else −1): what a scoreboard ranks by."""
        return self.task.primary_metric


class TaskEnv(_TaskOwner, gym.Env):
    """A batched task with one row as a Gymnasium env (subclasses set `make_task`)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, render_mode: str | None = None, **kwargs: Any):
        self._build(1, render_mode, kwargs)
        self.action_space = self.task.single_action_space
        self.observation_space = self.task.single_observation_space
        self._index = np.zeros(1, dtype=np.int64)
        self._needs_seed = True
        self._needs_reset = True  # before the first reset and after an episode end
        self._window: Any = None
        # "human" shows every k-th step so the window plays at render_fps in simulated time.
        self._render_every = max(1, round(1.0 / (self.dt * self.metadata["render_fps"])))

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """Start an episode; `seed` is None or an integer in [0, 2**64); no options are supported."""
        seed = check_seed(seed)
        check_options(options, ())
        super().reset(seed=seed)
        if seed is not None or self._needs_seed:
            first = seed if seed is not None else int(self.np_random.integers(2**62))
            self.task.seed(self._index, np.array([first], dtype=np.uint64))
            self._needs_seed = False
        self.task.reset(self._index)
        self._needs_reset = False
        return self.task.obs[0].copy(), self._step_info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self._needs_reset:
            raise ResetNeeded("step() called before reset() or after the episode ended: call reset() first")
        action = check_action(action, self.action_space.shape)[None]
        obs, reward, terminated, truncated, reward_terms = self.task.step(action)
        self._needs_reset = bool(terminated[0] or truncated[0])
        info = self._step_info()
        info.update({key: float(value[0]) for key, value in reward_terms.items()})
        if terminated[0] or truncated[0]:
            info["episode_metrics"] = {k: float(v[0]) for k, v in self.task.episode_metrics(self._index).items()}
        if self.render_mode == "human" and self.task.steps[0] % self._render_every == 0:
            self.render()
        return obs[0].copy(), float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def _step_info(self) -> dict[str, Any]:
        return {key: _row(value) for key, value in self.task.step_info().items()}

    def render(self) -> np.ndarray | None:
        if self.render_mode == "human":
            from envs.render.figure import HumanWindow

            frame = self.task.render_frame(0)
            if self._window is None:
                self._window = HumanWindow(str(self.spec.id if self.spec else type(self).__name__), frame.shape[1::-1])
            self._window.show(frame)
            return None
        if self.render_mode != "rgb_array":
            return None
        return self.task.render_frame(0)

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None
        super().close()


class TaskVectorEnv(_TaskOwner, VectorEnv):
    """A batched task with N rows as a native Gymnasium vector env, same-step autoreset."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25, "autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, num_envs: int = 1, render_mode: str | None = None, **kwargs: Any):
        if not (isinstance(num_envs, (int, np.integer)) and not isinstance(num_envs, bool) and num_envs >= 1):
            raise ValueError(f"num_envs={num_envs!r} is invalid: expected an integer >= 1")
        self.num_envs = num_envs = int(num_envs)
        self._build(num_envs, render_mode, kwargs)
        self.single_action_space = self.task.single_action_space
        self.single_observation_space = self.task.single_observation_space
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self._all = np.arange(num_envs)
        self._every = np.ones(num_envs, dtype=bool)
        self._seeded = False
        self._reset_done = False

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        """Reset all sub-envs, or those in `options["reset_mask"]` (Gymnasium's partial reset).

        `seed`: None, an integer s (sub-env i gets s + i) or a list of N integers, each in
        [0, 2**64). With a reset mask only the masked sub-envs are reseeded and reset; the
        others keep their state and observation, and info's "_key" masks mark the reset rows.
        """
        mask = self._reset_mask(check_options(options, ("reset_mask",)).get("reset_mask"))
        if mask is not None and not self._reset_done:
            raise ResetNeeded("reset_mask needs a full reset() first")
        seeds = self._seeds(seed)
        rows = self._all if mask is None else np.flatnonzero(mask)
        if seeds is not None:
            self.task.seed(rows, seeds[rows])
            self._seeded = True
        elif not self._seeded:
            first = int(np.random.SeedSequence().generate_state(1, np.uint32)[0])  # OS entropy
            self.task.seed(self._all, np.uint64(first) + np.arange(self.num_envs, dtype=np.uint64))
            self._seeded = True
        self.task.reset(rows)
        self._reset_done = True
        return self.task.obs.copy(), with_masks(self.task.step_info(), self._every if mask is None else mask)

    def _seeds(self, seed: Any) -> np.ndarray | None:
        """Per-row seeds as uint64, or None; ValueError on anything outside [0, 2**64)."""
        if seed is None:
            return None
        if not isinstance(seed, (list, tuple, np.ndarray)):
            first = check_seed(seed)
            if first + self.num_envs > SEED_LIMIT:
                raise ValueError(f"seed={seed!r} is invalid: seed + num_envs - 1 must stay below 2**64")
            return np.uint64(first) + np.arange(self.num_envs, dtype=np.uint64)
        if len(seed) != self.num_envs:
            raise ValueError(f"seed list has {len(seed)} entries for {self.num_envs} envs")
        values = [check_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
        if any(v is None for v in values):
            raise ValueError("seed list entries must be integers in [0, 2**64), not None")
        return np.array(values, dtype=np.uint64)

    def _reset_mask(self, mask: Any) -> np.ndarray | None:
        if mask is None:
            return None
        if not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (self.num_envs,)):
            raise ValueError(f"options['reset_mask'] must be a numpy bool array of shape ({self.num_envs},)")
        if not mask.any():
            raise ValueError("options['reset_mask'] must select at least one sub-env")
        return mask

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        """Same-step autoreset, laid out like gymnasium's SyncVectorEnv in that mode: the
        finished rows' last-step info (with `episode_metrics`) goes to `info["final_info"]`,
        their observation to `info["final_obs"]`, and the top level holds their reset info."""
        if not self._reset_done:
            raise ResetNeeded("step() called before reset(): call reset() first")
        actions = check_action(actions, (self.num_envs,) + self.single_action_space.shape)
        obs, reward, terminated, truncated, reward_terms = self.task.step(actions)
        done = terminated | truncated
        step_info = self.task.step_info()
        info = with_masks(step_info, self._every)
        finished = np.flatnonzero(done)
        if finished.size:
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i, row in zip(finished, obs[finished]):  # only on episode ends: object array by contract
                final_obs[i] = row.copy()
            full_metrics = {}
            for key, value in self.task.episode_metrics(finished).items():
                full_metrics[key] = np.full(self.num_envs, np.nan)
                full_metrics[key][finished] = value
            final_info = with_masks({**step_info, **reward_terms}, done)
            final_info["episode_metrics"], final_info["_episode_metrics"] = with_masks(full_metrics, done), done.copy()
            info["final_obs"], info["_final_obs"] = final_obs, done.copy()
            info["final_info"], info["_final_info"] = final_info, done.copy()
            self.task.reset(finished)
            obs = self.task.obs
            info.update(with_masks(self.task.step_info(), self._every))  # the new episodes' values
        info.update(with_masks(reward_terms, ~done))
        return obs.copy(), reward.astype(np.float64), terminated.copy(), truncated.copy(), info

    def trace_signals(self) -> dict[str, np.ndarray]:
        """True physical signals of every sub-env now (for plots; not an observation)."""
        return self.task.trace_signals()

    def render(self) -> tuple[np.ndarray, ...] | None:
        if self.render_mode != "rgb_array":
            return None
        return tuple(self.task.render_frame(i) for i in range(self.num_envs))
