"""SB3 glue: hyperparameter files, building agents on the native vector env, loading them.

Algorithms (rl-baselines3-zoo names): `ppo` and `sac` (stable-baselines3), `ppo_lstm`
(sb3-contrib's RecurrentPPO, an LSTM policy for partially observed tasks), `tqc` and `crossq`
(sb3-contrib's off-policy successors of SAC). Hyperparameters live in `configs/<algo>.yml`, keyed
by env id in the rl-baselines3-zoo format (`n_envs`, `n_timesteps`, `policy`, `normalize`,
`frame_stack`, `policy_kwargs`, then the algorithm's own keywords); a residual agent's in
`configs/<algo>-residual.yml`. A file may have a `default:` entry for env ids without their own; the
project's files have none, so an env without a block is refused (blocks measured below the env's
reference controller live in configs/experimental/, and the error points there). `frame_stack: k` feeds
the policy the last k observations (SB3's VecFrameStack after the normalisation; a new episode
starts from zeros), the other memory besides an LSTM. `hidden_observations: [block, ...]` names observation blocks
the agent is not shown: they reach it as 0, in training and whenever it is scored (inputs the task does not need that
a held-out set moves out of the training range). `curriculum:` lists training stages with their own env keywords
(agents/curriculum.py).
"""

from __future__ import annotations

import ast
import os
import pickle
import secrets
import warnings
from pathlib import Path
from typing import Any, Callable

import gymnasium as gym
import numpy as np
import yaml
from sb3_contrib import TQC, CrossQ, RecurrentPPO
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.utils import LinearSchedule
from stable_baselines3.common.vec_env import (
    VecEnv,
    VecEnvWrapper,
    VecFrameStack,
    VecMonitor,
    unwrap_vec_normalize,
)

import envs  # noqa: F401  (registers the environments)
from agents.vec_env import SB3VecEnv

ALGORITHMS: dict[str, type[BaseAlgorithm]] = {
    "ppo": PPO,
    "sac": SAC,
    "ppo_lstm": RecurrentPPO,
    "tqc": TQC,
    "crossq": CrossQ,
}
#: The module of each algorithm's policy classes, as a saved model.zip records it (its "data"
#: entry): how a model file tells which algorithm loads it.
POLICY_MODULES = {
    "stable_baselines3.common.policies": PPO,
    "stable_baselines3.ppo.policies": PPO,
    "stable_baselines3.sac.policies": SAC,
    "sb3_contrib.common.recurrent.policies": RecurrentPPO,
    "sb3_contrib.tqc.policies": TQC,
    "sb3_contrib.crossq.policies": CrossQ,
}
CONFIG_DIR = Path(__file__).resolve().parent.parent / "configs"
#: Keys of a hyperparameter entry that are not algorithm keywords.
ZOO_KEYS = (
    "n_envs",
    "n_timesteps",
    "policy",
    "normalize",
    "frame_stack",
    "hidden_observations",
    "env_kwargs",
    "curriculum",
)


#: Hyperparameters that take rl-zoo's linear schedule `lin_<start>`.
SCHEDULED_KEYS = ("learning_rate", "clip_range", "clip_range_vf")


class ConfigError(ValueError):
    """A hyperparameter file or entry that cannot be used."""


def config_path(algo: str, conf_file: str | os.PathLike | None = None, residual: bool = False) -> Path:
    """`conf_file`, or the algorithm's default file: configs/<algo>.yml, configs/<algo>-residual.yml
    for a residual agent."""
    if conf_file:
        return Path(conf_file)
    return CONFIG_DIR / f"{algo}-residual.yml" if residual else CONFIG_DIR / f"{algo}.yml"


def load_hyperparams(
    algo: str, env_id: str, conf_file: str | os.PathLike | None = None, residual: bool = False
) -> dict[str, Any]:
    """The hyperparameter entry for `env_id` (or `default`) from the algorithm's YAML file."""
    path = config_path(algo, conf_file, residual)
    if not path.is_file():
        raise ConfigError(f"hyperparameter file {path} does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise ConfigError(f"hyperparameter file {path} is not valid YAML: {err}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"hyperparameter file {path} must map env ids to hyperparameters")
    entry = data.get(env_id, data.get("default"))
    if not isinstance(entry, dict):
        raise ConfigError(f"hyperparameter file {path} has no entry for {env_id!r}{_experimental_hint(algo, env_id)}")
    return dict(entry)


def _experimental_hint(algo: str, env_id: str) -> str:
    """Where the block measured below the env's reference controller lives, if there is one."""
    path = CONFIG_DIR / "experimental" / f"{algo}.yml"
    try:
        has_entry = env_id in (yaml.safe_load(path.read_text()) or {})
    except (OSError, yaml.YAMLError, TypeError):
        has_entry = False
    if has_entry:
        return f" (configs/experimental/{algo}.yml has one, measured below the env's reference controller: pass -c)"
    return ""


def _parse_policy_kwargs(value: Any) -> dict[str, Any]:
    """rl-zoo writes policy_kwargs as a string "dict(net_arch=[64, 64], ...)"."""
    if value is None or isinstance(value, dict):
        return dict(value or {})
    import torch

    try:
        parsed = eval(str(value), {"__builtins__": {}}, {"dict": dict, "nn": torch.nn, "th": torch})  # noqa: S307
    except Exception as err:  # a typo in a config file deserves a readable message
        raise ConfigError(f"policy_kwargs {value!r} could not be parsed: {err}") from None
    if not isinstance(parsed, dict):
        raise ConfigError(f"policy_kwargs {value!r} must evaluate to a dict")
    return parsed


def schedule(key: str, value: Any) -> Any:
    """rl-zoo's `lin_<start>` (e.g. `learning_rate: lin_3e-4`): a value falling linearly from start to 0 over
    the run's n_timesteps (SB3's progress_remaining: a time budget that stops the run early stops it partway).
    A number written as YAML reads it as a string (`3e-4` without a dot) is that number; numbers pass as they are."""
    if not isinstance(value, str):
        return value
    text = value.removeprefix("lin_")
    try:
        number = float(text)
    except ValueError:
        number = float("nan")
    if not (np.isfinite(number) and number > 0.0):
        raise ConfigError(f"{key} {value!r} is invalid: expected a positive number or lin_<positive number>")
    return LinearSchedule(number, 0.0, 1.0) if text != value else number


def normalize_kwargs(value: Any) -> dict[str, Any] | None:
    """`normalize: true`, `false`, a mapping or rl-zoo's string "{'norm_obs': True, ...}"."""
    if value in (None, False):
        return None
    if value is True:
        return {}
    if isinstance(value, str):
        try:
            value = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            raise ConfigError(f"normalize {value!r} must be a bool or a dict literal") from None
    if not isinstance(value, dict):
        raise ConfigError(f"normalize {value!r} must be a bool or a dict")
    return dict(value)


def frame_stack(hyperparams: dict[str, Any]) -> int:
    """The entry's `frame_stack` (1: the observation alone)."""
    value = hyperparams.get("frame_stack", 1)
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 64:
        raise ConfigError(f"frame_stack {value!r} must be an integer in [1, 64]")
    return value


def hidden_observations(hyperparams: dict[str, Any]) -> tuple[str, ...]:
    """The entry's `hidden_observations` (none: the agent sees every block)."""
    value = hyperparams.get("hidden_observations", [])
    if not isinstance(value, list) or not all(isinstance(name, str) for name in value) or len(set(value)) < len(value):
        raise ConfigError(f"hidden_observations {value!r} must be a list of distinct observation block names")
    return tuple(value)


def hidden_columns(env_id: str, env_kwargs: dict[str, Any], names: tuple[str, ...]) -> np.ndarray:
    """The observation columns of blocks `names` on `env_id` built with `env_kwargs` (ConfigError for a name
    that is not one of its blocks)."""
    if not names:
        return np.zeros(0, dtype=np.intp)
    try:
        env = gym.make(env_id, **env_kwargs)
    except (ValueError, TypeError) as err:
        raise ConfigError(f"invalid env kwargs for {env_id}: {err}") from None
    try:
        layout = env.unwrapped.observation_layout
    finally:
        env.close()
    blocks = [block.name for block in layout.blocks]
    unknown = [name for name in names if name not in blocks]
    if unknown:
        raise ConfigError(f"hidden_observations {unknown} are not observation blocks of {env_id} (it has {blocks})")
    return np.concatenate([np.arange(layout.slice(name).start, layout.slice(name).stop) for name in names])


def check_hidden_observations(env_id: str, entry: dict[str, Any]) -> None:
    """ConfigError unless the entry's `hidden_observations` name blocks of `env_id` with the entry's env keywords
    (for the commands that start many runs from one entry: refused before the first)."""
    hidden_columns(env_id, entry.get("env_kwargs") or {}, hidden_observations(entry))


class HiddenObservations(VecEnvWrapper):
    """Observation columns `columns` set to 0 (the terminal observations SB3 bootstraps from included)."""

    def __init__(self, venv: VecEnv, columns: np.ndarray):
        super().__init__(venv)
        self.columns = columns

    def _hide(self, obs: np.ndarray) -> np.ndarray:
        obs = np.array(obs, copy=True)
        obs[..., self.columns] = 0.0
        return obs

    def reset(self) -> np.ndarray:
        return self._hide(self.venv.reset())

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        for info in infos:
            if "terminal_observation" in info:
                info["terminal_observation"] = self._hide(info["terminal_observation"])
        return self._hide(obs), rewards, dones, infos


def stacked(venv: VecEnv, n_stack: int) -> VecEnv:
    """`venv` feeding the last `n_stack` observations (oldest first), or `venv` itself for 1."""
    return venv if n_stack == 1 else VecFrameStack(venv, n_stack)


def make_vector_env(
    env_id: str, n_envs: int, seed: int, env_kwargs: dict[str, Any], residual: Any = None
) -> gym.vector.VectorEnv:
    """Native vector env, reset on seeds seed + i (→ residual wrapper when `residual` is a
    `ResidualSpec`). ConfigError if the env keywords or the seeds fail the env, when it is built or
    first reset."""
    seeds = [seed + i for i in range(n_envs)]
    try:
        vector_env = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **env_kwargs)
        # Reset now, with the seeds SB3's first reset uses (same episodes): an error that
        # only a reset shows then comes before the model is built, not inside learn().
        vector_env.reset(seed=seeds)
    except (ValueError, TypeError) as err:
        raise ConfigError(f"invalid env kwargs for {env_id}: {err}") from None
    if residual is None:
        return vector_env
    from agents.residual import ResidualVectorEnv

    try:  # e.g. a baseline refusing an env whose actions are not its motor torques
        return ResidualVectorEnv(vector_env, env_id, residual)
    except ValueError as err:
        raise ConfigError(f"residual on {residual.baseline!r} with env kwargs {env_kwargs}: {err}") from None


def make_vec_env(
    env_id: str,
    n_envs: int,
    seed: int,
    env_kwargs: dict[str, Any],
    residual: Any = None,
    hidden: tuple[str, ...] = (),
) -> VecEnv:
    """`make_vector_env` → SB3 adapter → VecMonitor (episode returns for the logger) → the `hidden` observation
    blocks set to 0."""
    venv = VecMonitor(SB3VecEnv(make_vector_env(env_id, n_envs, seed, env_kwargs, residual)))
    venv.seed(seed)
    return HiddenObservations(venv, hidden_columns(env_id, env_kwargs, hidden)) if hidden else venv


def build_model(
    algo: str, venv: VecEnv, hyperparams: dict[str, Any], seed: int, device: str, tensorboard_log: str | None
) -> BaseAlgorithm:
    """An untrained agent of `algo` from a hyperparameter entry."""
    kwargs = {k: v for k, v in hyperparams.items() if k not in ZOO_KEYS}
    if "policy_kwargs" in kwargs:
        kwargs["policy_kwargs"] = _parse_policy_kwargs(kwargs["policy_kwargs"])
    for key in SCHEDULED_KEYS:
        if key in kwargs:
            kwargs[key] = schedule(key, kwargs[key])
    try:
        return ALGORITHMS[algo](
            hyperparams.get("policy", "MlpLstmPolicy" if algo == "ppo_lstm" else "MlpPolicy"),
            venv,
            seed=seed,
            device=device,
            tensorboard_log=tensorboard_log,
            verbose=0,
            **kwargs,
        )
    except (TypeError, ValueError, AssertionError) as err:  # SB3 checks values with asserts
        raise ConfigError(f"{algo} hyperparameters are invalid: {err}") from None


def _temporary(path: Path) -> str:
    """A new empty file beside `path`, created as open() would (0o666 less the umask; mkstemp
    gives 0o600, and the renamed file keeps its mode: a model others could not read)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    while True:
        tmp = path.parent / f".{path.stem}.{secrets.token_hex(4)}{path.suffix}"
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            return str(tmp)
        except FileExistsError:  # another writer drew the same name: draw again
            continue


def atomic_write(path: str | os.PathLike, write: Callable[[str], None]) -> None:
    """Call write(tmp_path), then rename over `path`: readers never see half a file."""
    save_together({Path(path): write})


def save_together(writers: dict[Path, Callable[[str], None]]) -> None:
    """Write every file to a temporary name first, then rename them all: a failure while
    writing leaves the old set untouched (only the renames, microseconds, are not atomic)."""
    temporaries: dict[Path, str] = {}
    try:
        for path, write in writers.items():
            temporaries[path] = _temporary(path)
            write(temporaries[path])
        for path, tmp in temporaries.items():
            os.replace(tmp, path)
    finally:
        for tmp in temporaries.values():
            if os.path.exists(tmp):
                os.unlink(tmp)


def save_agent(model: BaseAlgorithm, venv: VecEnv, folder: Path, prefix: str = "") -> None:
    """Save `<prefix>model.zip` and, when normalising, `<prefix>vecnormalize.pkl` as a pair."""
    writers: dict[Path, Callable[[str], None]] = {folder / f"{prefix}model.zip": model.save}
    normalization = unwrap_vec_normalize(venv)  # below a VecFrameStack when the run stacks frames
    if normalization is not None:
        writers[folder / f"{prefix}vecnormalize.pkl"] = normalization.save
    save_together(writers)


#: An observation entry whose squared deviations from its mean, summed over the agent's training (VecNormalize's
#: running variance times its count), stay below this was constant there: a preview point beyond every training
#: corner, the speed of a fixed-speed scenario. A constant x leaves only the running statistics' prior, 1e-4·(1 + x²)
#: (below 3e-3 within the observation bounds), and a normalised value of about 0 on every training step, so the policy
#: has no learned response to it; on a test set that moves it, the normalisation would magnify the change 10⁴-fold and
#: clip it at ±10. In the trained agents the constant entries sum to 1.00e-4 to 1.04e-4, the least varying live one
#: (Cornering-v0's lateral offset, std 8.6e-3) to 3.7 (docs/leaderboard.md, "Inputs training held constant").
CONSTANT_INPUT_SPREAD = 1e-2


class AgentController:
    """A trained SB3 agent behind the controller protocol of `baselines.base`. It keeps what
    the policy remembers per batch row, as training fed it: the last k observations of a
    frame-stacking agent (k from the model's observation width) and an LSTM's states, both
    cleared where an episode ends. The columns of its `hidden_observations` reach it as 0, as in
    training; observation entries its training held constant (`CONSTANT_INPUT_SPREAD`) are fed
    their training value, 0 after the normalisation."""

    privileged = False

    def __init__(
        self,
        name: str,
        model: BaseAlgorithm,
        obs_rms: Any | None,
        clip_obs: float,
        epsilon: float,
        hidden: np.ndarray | None = None,
    ):
        self.name = name
        self.model = model
        self.hidden = np.zeros(0, dtype=np.intp) if hidden is None else hidden
        self.obs_rms = obs_rms
        self.clip_obs = clip_obs
        self.epsilon = epsilon
        self.constant_inputs = None if obs_rms is None else obs_rms.var * obs_rms.count < CONSTANT_INPUT_SPREAD
        self.recurrent = isinstance(model, RecurrentPPO)
        self.frames: np.ndarray | None = None  # (rows, policy width) stacked observations
        self.lstm_states: Any = None
        self.episode_start: np.ndarray | None = None

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.frames = None
        self.lstm_states = None
        self.episode_start = np.ones(num_envs, dtype=bool)

    def episode_done(self, done: np.ndarray) -> None:
        if self.frames is not None:
            self.frames[done] = 0.0
        if self.episode_start is not None:
            self.episode_start = self.episode_start | done

    def _stack(self, obs: np.ndarray) -> np.ndarray:
        """Shift the newest observation into each row's frames (VecFrameStack's order)."""
        width = int(np.prod(self.model.observation_space.shape))
        if width == obs.shape[1]:
            return obs
        if width % obs.shape[1]:
            raise ValueError(
                f"agent {self.name!r} takes observations of width {width}, not a multiple of the env's {obs.shape[1]}"
            )
        if self.frames is None or self.frames.shape[0] != obs.shape[0]:
            self.frames = np.zeros((obs.shape[0], width))
        self.frames = np.roll(self.frames, -obs.shape[1], axis=1)
        self.frames[:, -obs.shape[1] :] = obs
        return self.frames

    def standardised(self, obs: np.ndarray) -> np.ndarray:
        """VecNormalize's frozen observation transform before its clip: (obs − mean) / std over the training."""
        return (obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon)

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        if self.hidden.size:
            obs = np.array(obs, dtype=np.float64)
            obs[:, self.hidden] = 0.0
        if self.obs_rms is not None:
            obs = np.clip(self.standardised(obs), -self.clip_obs, self.clip_obs)
            obs[:, self.constant_inputs] = 0.0
        policy_obs = self._stack(np.asarray(obs, dtype=np.float64)).astype(np.float32)
        if not self.recurrent:
            action, _ = self.model.predict(policy_obs, deterministic=True)
            return np.asarray(action, dtype=np.float64)
        if self.episode_start is None or self.episode_start.shape[0] != obs.shape[0]:
            self.episode_start, self.lstm_states = np.ones(obs.shape[0], dtype=bool), None
        action, self.lstm_states = self.model.predict(
            policy_obs, state=self.lstm_states, episode_start=self.episode_start, deterministic=True
        )
        self.episode_start = np.zeros(obs.shape[0], dtype=bool)
        return np.asarray(action, dtype=np.float64)


def resolve_agent_path(path: str | os.PathLike) -> tuple[Path, Path | None]:
    """(model zip, normalisation pickle or None) from a run folder or a model file."""
    path = Path(path)
    if path.is_dir():
        for name in ("best_model.zip", "model.zip"):
            if (path / name).is_file():
                stats = path / ("best_vecnormalize.pkl" if name == "best_model.zip" else "vecnormalize.pkl")
                return path / name, stats if stats.is_file() else None
        raise FileNotFoundError(f"no best_model.zip or model.zip in {path}")
    if not path.is_file():
        raise FileNotFoundError(f"model file {path} does not exist")
    stem = path.name[: -len("model.zip")] if path.name.endswith("model.zip") else ""
    stats = path.with_name(f"{stem}vecnormalize.pkl")
    return path, stats if stats.is_file() else None


def algorithm_of(model_path: Path) -> type[BaseAlgorithm] | None:
    """The algorithm class a saved model.zip was trained with, from its policy's module
    (None when the file does not say: an old or foreign zip)."""
    import json
    import zipfile

    try:
        with zipfile.ZipFile(model_path) as archive:
            data = json.loads(archive.read("data"))
        return POLICY_MODULES.get(data["policy_class"]["__module__"])
    except (OSError, KeyError, TypeError, ValueError, zipfile.BadZipFile):
        return None


#: What SB3 2.9 warns on loading any off-policy model saved with n-step returns: the saved model names its
#: `NStepReplayBuffer` class, which SB3 then takes for a custom buffer. The warning is wrong there: the saved
#: `replay_buffer_kwargs` carry the n-step length and discount, and the loaded buffer has them (tests/test_sb3.py).
SPURIOUS_N_STEP_WARNING = r"`n_steps=\d+` is ignored because a custom `replay_buffer_class` \(`NStepReplayBuffer`\)"


def load_model(algo_class: type[BaseAlgorithm], path: str | os.PathLike, **kwargs: Any) -> BaseAlgorithm:
    """`algo_class.load(path, **kwargs)` without SB3's spurious n-step warning (`SPURIOUS_N_STEP_WARNING`)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=SPURIOUS_N_STEP_WARNING, category=UserWarning)
        return algo_class.load(path, **kwargs)


def run_hidden_columns(path: str | os.PathLike) -> np.ndarray | None:
    """The observation columns the run beside a model hid (its config.yml's `hidden_observations`; None for a model
    without a run folder). ValueError if the run's entry or env keywords do not resolve."""
    from agents.residual import run_config, run_config_path

    run = run_config(path)
    where = run_config_path(path)
    hyperparams = run.get("hyperparams", {})
    if not isinstance(hyperparams, dict):
        raise ValueError(f"{where}: hyperparams must be a mapping, got {hyperparams!r}")
    try:
        names = hidden_observations(hyperparams)
        if not names:
            return None
        env_id, env_kwargs = run.get("env"), run.get("env_kwargs") or {}
        if not isinstance(env_id, str) or env_id not in gym.registry or not isinstance(env_kwargs, dict):
            raise ConfigError(f"env {env_id!r} with env_kwargs {env_kwargs!r} is not a registered env and a mapping")
        return hidden_columns(env_id, env_kwargs, names)
    except ConfigError as err:
        raise ValueError(f"{where}: {err}") from None


def load_agent(name: str, path: str | os.PathLike, device: str = "cpu") -> AgentController:
    """Load an agent (its observation normalisation and the observation blocks its run hid) saved by train.py."""
    model_path, stats_path = resolve_agent_path(path)
    known = algorithm_of(model_path)
    model = None
    errors = []
    for algo_class in [known] if known else ALGORITHMS.values():
        try:
            model = load_model(algo_class, model_path, device=device)
            break
        except Exception as err:  # wrong algorithm class: try the next one
            errors.append(f"{algo_class.__name__}: {err}")
    if model is None:
        names = "/".join(cls.__name__ for cls in ALGORITHMS.values())
        raise ValueError(f"{model_path} is not a {names} model ({'; '.join(errors)})")
    obs_rms, clip_obs, epsilon = None, 10.0, 1e-8
    if stats_path is not None:
        try:
            with open(stats_path, "rb") as handle:
                stats = pickle.load(handle)
            norm_obs = bool(stats.norm_obs)
        except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError, IndexError, TypeError) as err:
            raise ValueError(f"{stats_path} is not a VecNormalize pickle saved by train.py ({err})") from None
        if norm_obs:
            obs_rms, clip_obs, epsilon = stats.obs_rms, stats.clip_obs, stats.epsilon
    return AgentController(name, model, obs_rms, clip_obs, epsilon, run_hidden_columns(model_path))
