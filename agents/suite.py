"""A leaderboard suite file (YAML), validated before any trial starts (docs/leaderboard.md).

    name: short
    envs:
      chassis/Traction-v0:
        algos: [ppo, sac]          # ppo_lstm, tqc, crossq; residual:<baseline> (a PPO residual on it)
        agents:                    # optional: labelled variants, trained and scored beside the algos
          ppo_slip_target: {algo: ppo, env_kwargs: {action_mode: slip_target}, conf_file: configs/ppo.yml,
                            time_budget: 600}
        seeds: [0, 1, 2]
        timesteps: 1200000         # and/or time_budget: seconds per training run
        env_kwargs: {}             # training env keywords
        baselines: all             # or a list of names
        test_sets:
          default: {episodes: 64, seed: 1000}
          test:    {episodes: 64, seed: 2000, env_kwargs: {scenario: test}}

Optional per env: `n_envs` (batched training envs, default the config's), `eval_freq` (periodic
evaluation every N timesteps: the learning curve and the best model, default 50 000) and
`checkpoint_freq` (a checkpoint every N timesteps, default 50 000, so a killed trial resumes) and
`residual_scale` (the range of a residual agent's correction, train.py's --residual-scale, default 0.1).
An `agents` entry names a variant by its label (letters, digits, `_`, `-`, `.`; not an algo's or a baseline's
name): its `algo` (as in `algos`), its training env keywords on top of the env's `env_kwargs` (an action mode, a
reward option), and optionally its hyperparameter file (train.py's --conf-file) and its own `timesteps` and/or
`time_budget` (each replacing the env's for its runs: an agent that learns more slowly than the others of its env).
`algos` may then be empty.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from agents.cli import ALGORITHM_NAMES

ALGORITHMS = ALGORITHM_NAMES
RESIDUAL = "residual:"
ENV_KEYS = {
    "algos",
    "agents",
    "seeds",
    "timesteps",
    "time_budget",
    "env_kwargs",
    "baselines",
    "test_sets",
    "n_envs",
    "eval_freq",
    "checkpoint_freq",
    "residual_scale",
}
TEST_SET_KEYS = {"episodes", "seed", "env_kwargs"}
AGENT_KEYS = {"algo", "env_kwargs", "conf_file", "timesteps", "time_budget"}
PROJECT_ROOT = Path(__file__).resolve().parents[1]
LABEL_CHARACTERS = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.")
SUITE_KEYS = {"name", "description", "envs"}


class SuiteError(ValueError):
    """A suite file that cannot run: one line naming the file, the entry and the problem."""


@dataclass(frozen=True)
class TestSet:
    name: str
    episodes: int
    seed: int
    env_kwargs: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class AgentVariant:
    """A labelled learned agent of an env plan: its algo, its own training env keywords and config file, and its
    own training budget (None: the env plan's)."""

    label: str
    algo: str
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    conf_file: str | None = None
    timesteps: int | None = None
    time_budget: float | None = None


@dataclass(frozen=True)
class EnvPlan:
    env_id: str
    algos: tuple[str, ...]
    seeds: tuple[int, ...]
    timesteps: int | None
    time_budget: float | None
    env_kwargs: dict[str, Any]
    baselines: tuple[str, ...]
    test_sets: tuple[TestSet, ...]
    n_envs: int = -1
    eval_freq: int = 50_000
    checkpoint_freq: int = 50_000
    residual_scale: float = 0.1
    agents: tuple[AgentVariant, ...] = ()


@dataclass(frozen=True)
class Suite:
    name: str
    envs: tuple[EnvPlan, ...]

    def only(self, env_ids: list[str] | None) -> "Suite":
        """The suite restricted to `env_ids` (None: all); SuiteError for an id it does not hold."""
        if not env_ids:
            return self
        unknown = sorted(set(env_ids) - {plan.env_id for plan in self.envs})
        if unknown:
            raise SuiteError(f"--only {unknown}: not in suite {self.name!r} ({[p.env_id for p in self.envs]})")
        return Suite(self.name, tuple(plan for plan in self.envs if plan.env_id in env_ids))


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _positive(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0


def algo_parts(algo: str) -> tuple[str, str | None]:
    """("ppo", None), ("sac", None) or ("ppo", baseline) for "residual:<baseline>"."""
    if algo.startswith(RESIDUAL):
        return "ppo", algo[len(RESIDUAL) :]
    return algo, None


def _check_algo(where: str, env_id: str, algo: Any) -> str:
    from baselines import baseline_names

    if not isinstance(algo, str):
        raise SuiteError(f"{where}: an algo must be a name, got {algo!r}")
    name, baseline = algo_parts(algo)
    if baseline is None and name not in ALGORITHMS:
        raise SuiteError(f"{where}: unknown algo {algo!r}; choose from {list(ALGORITHMS)} or residual:<baseline>")
    if baseline is not None and baseline not in baseline_names(env_id):
        raise SuiteError(f"{where}: {algo!r}: no baseline {baseline!r} for {env_id} ({baseline_names(env_id)})")
    return algo


def _check_config(where: str, env_id: str, algo: str, conf_file: str | None) -> None:
    """The trial's hyperparameter file has an entry for the env, whose hidden observations are blocks of the env
    (train.py would refuse either mid-campaign)."""
    from agents.sb3 import ConfigError, check_hidden_observations, load_hyperparams

    name, baseline = algo_parts(algo)
    try:
        check_hidden_observations(env_id, load_hyperparams(name, env_id, conf_file, residual=baseline is not None))
    except ConfigError as err:
        raise SuiteError(f"{where}: {algo!r}: {err}") from None


def _check_algos(where: str, env_id: str, algos: Any, allow_empty: bool) -> tuple[str, ...]:
    if not (isinstance(algos, list) and (algos or allow_empty)):
        raise SuiteError(f"{where}: algos must be a non-empty list of names, got {algos!r}")
    for algo in algos:
        _check_algo(where, env_id, algo)
        _check_config(where, env_id, algo, None)
    if len(set(algos)) != len(algos):
        raise SuiteError(f"{where}: algos are listed twice: {algos}")
    return tuple(algos)


def _conf_file(where: str, value: Any) -> str | None:
    """The absolute path of a hyperparameter file given relative to the working directory or to the project's
    root (`configs/…` works from anywhere); absolute because Tune runs each trial in its own working directory."""
    if value is None:
        return None
    if isinstance(value, str) and value:
        for path in (Path(value), PROJECT_ROOT / value):
            if path.is_file():
                return str(path.resolve())
    raise SuiteError(f"{where}: conf_file {value!r} is not a file")


def _check_agents(
    where: str, env_id: str, value: Any, algos: tuple[str, ...], base_kwargs: dict[str, Any]
) -> tuple[AgentVariant, ...]:
    from baselines import baseline_names

    if value is None:
        return ()
    if not (isinstance(value, dict) and value):
        raise SuiteError(f"{where}: agents must be a non-empty mapping label → {{{', '.join(sorted(AGENT_KEYS))}}}")
    variants = []
    for label, spec in value.items():
        here = f"{where}.agents.{label}"
        if not (isinstance(label, str) and label and set(label) <= LABEL_CHARACTERS):
            raise SuiteError(f"{here}: a label is letters, digits, '_', '-' or '.', got {label!r}")
        if label in algos or label in ALGORITHMS or label in baseline_names(env_id):
            raise SuiteError(f"{here}: the label {label!r} is already an algo's or a baseline's name")
        _check_keys(here, spec, AGENT_KEYS)
        if "algo" not in spec:
            raise SuiteError(f"{here}: give its algo ({list(ALGORITHMS)} or residual:<baseline>)")
        conf_file = _conf_file(here, spec.get("conf_file"))
        algo = _check_algo(here, env_id, spec["algo"])
        _check_config(here, env_id, algo, conf_file)
        own = _check_kwargs(here, env_id, spec.get("env_kwargs"))
        _check_kwargs(here, env_id, {**base_kwargs, **own})  # valid together with the env's keywords
        timesteps, budget = _budget(here, spec)
        variants.append(AgentVariant(label, algo, own, conf_file, timesteps, budget))
    return tuple(variants)


def _check_seeds(where: str, seeds: Any) -> tuple[int, ...]:
    from envs.batched import SEED_LIMIT

    if not (isinstance(seeds, list) and seeds and all(_is_int(s) and 0 <= s < SEED_LIMIT for s in seeds)):
        raise SuiteError(f"{where}: seeds must be a non-empty list of integers in [0, 2**64), got {seeds!r}")
    if len(set(seeds)) != len(seeds):
        raise SuiteError(f"{where}: seeds are listed twice: {seeds}")
    return tuple(seeds)


def _check_kwargs(where: str, env_id: str, kwargs: Any) -> dict[str, Any]:
    from agents.cli import CliError, check_env_kwargs

    if kwargs is None:
        return {}
    if not isinstance(kwargs, dict):
        raise SuiteError(f"{where}: env_kwargs must be a mapping, got {kwargs!r}")
    try:
        check_env_kwargs(env_id, kwargs)
    except CliError as err:
        raise SuiteError(f"{where}: {err}") from None
    return dict(kwargs)


def _check_baselines(where: str, env_id: str, value: Any) -> tuple[str, ...]:
    from baselines import baseline_names

    if value in (None, "all"):
        return tuple(baseline_names(env_id, listed_only=True))
    if not (isinstance(value, list) and all(isinstance(b, str) for b in value)):
        raise SuiteError(f"{where}: baselines must be 'all' or a list of names, got {value!r}")
    unknown = [b for b in value if b not in baseline_names(env_id)]
    if unknown:
        raise SuiteError(f"{where}: unknown baselines {unknown} for {env_id}; choose from {baseline_names(env_id)}")
    return tuple(dict.fromkeys(value))


def _check_test_sets(where: str, env_id: str, value: Any) -> tuple[TestSet, ...]:
    from envs.batched import SEED_LIMIT

    if not (isinstance(value, dict) and value):
        raise SuiteError(f"{where}: test_sets must be a non-empty mapping name → {{episodes, seed, env_kwargs}}")
    sets = []
    for name, spec in value.items():
        here = f"{where}.test_sets.{name}"
        if not isinstance(spec, dict) or set(spec) - TEST_SET_KEYS:
            raise SuiteError(f"{here}: expected a mapping with keys {sorted(TEST_SET_KEYS)}, got {spec!r}")
        episodes, seed = spec.get("episodes", 64), spec.get("seed", 1000)
        if not (_is_int(episodes) and episodes >= 1):
            raise SuiteError(f"{here}: episodes must be an integer >= 1, got {episodes!r}")
        if not (_is_int(seed) and 0 <= seed and seed + episodes <= SEED_LIMIT):
            raise SuiteError(f"{here}: seed must be an integer >= 0 (seed + episodes < 2**64), got {seed!r}")
        sets.append(TestSet(str(name), episodes, seed, _check_kwargs(here, env_id, spec.get("env_kwargs"))))
    return tuple(sets)


def _count(where: str, key: str, value: Any, default: int, allow_config: bool = False) -> int:
    if value is None:
        return default
    if not _is_int(value) or (value < 1 and not (allow_config and value == -1)):
        raise SuiteError(f"{where}: {key} must be a positive integer, got {value!r}")
    return value


def _check_keys(where: str, data: Any, allowed: set[str]) -> None:
    """`data` is a mapping whose keys are among `allowed`."""
    if not isinstance(data, dict):
        raise SuiteError(f"{where}: expected a mapping with keys among {sorted(allowed)}, got {data!r}")
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise SuiteError(f"{where}: unknown keys {unknown}; expected some of {sorted(allowed)}")


def parse_env(env_id: str, entry: Any) -> EnvPlan:
    import envs

    where = f"envs.{env_id}"
    if env_id not in envs.ENVIRONMENTS:
        raise SuiteError(f"{where}: unknown env; choose from {list(envs.ENVIRONMENTS)}")
    _check_keys(where, entry, ENV_KEYS)
    timesteps, budget = _budget(where, entry)
    if timesteps is None and budget is None:
        raise SuiteError(f"{where}: give timesteps, time_budget or both")
    algos = _check_algos(where, env_id, entry.get("algos", [] if "agents" in entry else ["ppo"]), "agents" in entry)
    env_kwargs = _check_kwargs(where, env_id, entry.get("env_kwargs"))
    return EnvPlan(
        env_id=env_id,
        algos=algos,
        agents=_check_agents(where, env_id, entry.get("agents"), algos, env_kwargs),
        seeds=_check_seeds(where, entry.get("seeds", [0])),
        timesteps=timesteps,
        time_budget=budget,
        env_kwargs=env_kwargs,
        baselines=_check_baselines(where, env_id, entry.get("baselines", "all")),
        test_sets=_check_test_sets(where, env_id, entry.get("test_sets")),
        n_envs=_count(where, "n_envs", entry.get("n_envs"), -1, allow_config=True),
        eval_freq=_count(where, "eval_freq", entry.get("eval_freq"), 50_000),
        checkpoint_freq=_count(where, "checkpoint_freq", entry.get("checkpoint_freq"), 50_000),
        residual_scale=_scale(where, entry.get("residual_scale", 0.1)),
    )


def _budget(where: str, entry: dict[str, Any]) -> tuple[int | None, float | None]:
    """(timesteps, time_budget) of an env or agent entry, each None where it gives none."""
    timesteps, budget = entry.get("timesteps"), entry.get("time_budget")
    if timesteps is not None and not (_is_int(timesteps) and timesteps >= 1):
        raise SuiteError(f"{where}: timesteps must be a positive integer, got {timesteps!r}")
    if budget is not None and not _positive(budget):
        raise SuiteError(f"{where}: time_budget must be a positive number of seconds, got {budget!r}")
    return timesteps, None if budget is None else float(budget)


def _scale(where: str, value: Any) -> float:
    if not (_positive(value) and value <= 1.0):
        raise SuiteError(f"{where}: residual_scale must be a number in (0, 1], got {value!r}")
    return float(value)


def parse_suite(data: Any, source: str = "suite") -> Suite:
    _check_keys(source, data, SUITE_KEYS)
    name, entries = data.get("name"), data.get("envs")
    if not (isinstance(name, str) and name.strip()):
        raise SuiteError(f"{source}: name must be a non-empty string")
    if not (isinstance(entries, dict) and entries):
        raise SuiteError(f"{source}: envs must be a non-empty mapping env id → entry")
    try:
        return Suite(name, tuple(parse_env(str(env_id), entry) for env_id, entry in entries.items()))
    except SuiteError as err:
        raise SuiteError(f"{source}: {err}") from None


def load_suite(path: str | Path) -> Suite:
    """The validated suite in `path`; SuiteError (one line) for a missing, malformed or invalid file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise SuiteError(f"{path}: cannot read the suite file: {err.strerror or err}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        raise SuiteError(f"{path}: malformed YAML{at}: {getattr(err, 'problem', err)}") from None
    return parse_suite(data, str(path))
