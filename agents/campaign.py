"""Leaderboard campaigns on Ray (docs/leaderboard.md): every (env, algo, seed) of a suite trained as a
Ray Tune trial through train.py's own code path, then every trained agent and every listed baseline
scored on every test set, on the same episodes, through evaluate.py's code path (as Ray tasks).

The output folder holds the campaign's whole state, so a rerun of the same command is idempotent:

    runs/<env>/<label>/seed_<s>/<algo>/<env>_1/  train.py's run folder (checkpoints, evaluations.csv); the
                                                 label is the algo's, or an `agents` variant's
    trials/<trial>.yml                           finished or failed (with the error), wall time, timesteps
    scores/<env>/<test set>/<controller>.json    per-episode metrics and returns, with the fingerprint of
                                                 what produced them (test set, agent checkpoint, the code
                                                 of the envs and baselines)

A trial whose record says finished with the same spec, trained with the hyperparameters its config file
holds today, is skipped; one whose config block or spec (a budget) changed is trained again from scratch; one
that was interrupted (its worker killed, the machine stopped) resumes from its last checkpoint; a scoring whose
fingerprint matches is not rerun.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import io
import json
import os
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents.suite import AgentVariant, EnvPlan, Suite, TestSet, algo_parts

#: What every Ray worker of the campaign runs with: one thread per torch process (two torch
#: processes with default threading slow each other several times on a small machine).
WORKER_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
#: The object store of an embedded Ray: the campaign passes only small records through it.
OBJECT_STORE_BYTES = 100 * 1024**2


def stem(env_id: str) -> str:
    return env_id.replace("/", "_")


def safe(label: str) -> str:
    return label.replace(":", "-").replace("/", "_")


@dataclass(frozen=True)
class Trial:
    """One training run of a campaign."""

    env_id: str
    algo: str  # as in the suite: ppo, sac, residual:<baseline>
    seed: int
    timesteps: int | None
    time_budget: float | None
    env_kwargs: dict[str, Any]
    n_envs: int
    eval_freq: int
    checkpoint_freq: int
    residual_scale: float = 0.1
    label: str = ""  # an `agents` variant's label; empty: the algo is the label
    conf_file: str | None = None

    @property
    def controller(self) -> str:
        """The name the agent is scored and reported under."""
        return self.label or self.algo

    @property
    def name(self) -> str:
        return f"{stem(self.env_id)}__{safe(self.controller)}__seed{self.seed}"

    def log_folder(self, out: Path) -> Path:
        return out / "runs" / stem(self.env_id) / safe(self.controller) / f"seed_{self.seed}"

    def run_dir(self, out: Path) -> Path:
        """train.py's run folder of this trial (the first one under its own log folder)."""
        return self.log_folder(out) / algo_parts(self.algo)[0] / f"{stem(self.env_id)}_1"

    def record_path(self, out: Path) -> Path:
        return out / "trials" / f"{self.name}.yml"

    def spec(self) -> dict[str, Any]:
        """What the trial's record must match to count as finished (a plain algo's spec has no variant fields,
        so records written before variants existed still match)."""
        spec = asdict(self)
        for key in ("label", "conf_file"):
            if not spec[key]:
                del spec[key]
        return spec


def trials_of(suite: Suite) -> list[Trial]:
    trials = []
    for plan in suite.envs:
        rest = (plan.n_envs, plan.eval_freq, plan.checkpoint_freq, plan.residual_scale)
        agents = [AgentVariant("", algo) for algo in plan.algos] + list(plan.agents)
        for agent in agents:
            timesteps = plan.timesteps if agent.timesteps is None else agent.timesteps
            budget = plan.time_budget if agent.time_budget is None else agent.time_budget
            kwargs = {**plan.env_kwargs, **agent.env_kwargs}
            trials += [
                Trial(plan.env_id, agent.algo, seed, timesteps, budget, kwargs, *rest, agent.label, agent.conf_file)
                for seed in plan.seeds
            ]
    return trials


def read_record(path: Path) -> dict[str, Any] | None:
    try:
        record = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError):
        return None
    return record if isinstance(record, dict) else None


def is_finished(trial: Trial, out: Path) -> bool:
    record = read_record(trial.record_path(out))
    finished = bool(record and record.get("status") == "finished" and record.get("spec") == trial.spec())
    return finished and trained_with_current_config(trial, out)


def current_hyperparams(trial: Trial) -> tuple[dict[str, Any], dict[str, Any]]:
    """(hyperparameters, env keywords) the trial's config file gives today, as train.py records them."""
    from agents.sb3 import load_hyperparams

    algo, baseline = algo_parts(trial.algo)
    block = load_hyperparams(algo, trial.env_id, trial.conf_file, residual=baseline is not None)
    env_kwargs = {**(block.pop("env_kwargs", None) or {}), **trial.env_kwargs}
    return {k: v for k, v in block.items() if k not in ("n_envs", "n_timesteps")}, env_kwargs


def trained_with_current_config(trial: Trial, out: Path) -> bool:
    """The trial's run folder was trained with the hyperparameters its config file holds today: an edited
    config block (a fixed SAC setup, a new reward option) retrains instead of reusing the old agent."""
    run = read_record(trial.run_dir(out) / "config.yml")
    if run is None:
        return False
    hyperparams, env_kwargs = current_hyperparams(trial)
    return run.get("hyperparams") == hyperparams and run.get("env_kwargs") == env_kwargs


def trains_afresh(trial: Trial, out: Path) -> bool:
    """The trial's run folder is not continued: it was trained with another config block, or it finished under
    another spec (a new budget: continuing a finished run trains another agent than a fresh run with that budget
    would, and its record would count only the added time). An interrupted run (no finished record) resumes."""
    record = read_record(trial.record_path(out))
    finished_otherwise = bool(record and record.get("status") == "finished" and record.get("spec") != trial.spec())
    return finished_otherwise or not trained_with_current_config(trial, out)


def write_text(path: Path, text: str) -> None:
    """`text` into `path` atomically (temp file + rename), creating its folder."""
    from agents.sb3 import atomic_write

    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda p: Path(p).write_text(text))


def write_yaml(path: Path, data: dict[str, Any]) -> None:
    write_text(path, yaml.safe_dump(data, sort_keys=False))


def train_argv(trial: Trial, out: Path) -> list[str]:
    """train.py's command line for the trial: new, or resumed from its checkpoint."""
    algo, residual = algo_parts(trial.algo)
    common = ["--score-episodes", "0", "--no-progress", "--checkpoint-freq", str(trial.checkpoint_freq)]
    common += ["--eval-freq", str(trial.eval_freq)]
    if trial.time_budget is not None:
        common += ["--time-budget", str(trial.time_budget)]
    budget = ["-n", str(trial.timesteps)] if trial.timesteps is not None else ["-n", str(10**12)]
    run_dir = trial.run_dir(out)
    if (run_dir / "config.yml").is_file() and (run_dir / "model.zip").is_file():
        return ["--resume", str(run_dir), *budget, *common]
    argv = ["--algo", algo, "--env", trial.env_id, "--seed", str(trial.seed), *budget, *common]
    argv += ["--log-folder", str(trial.log_folder(out)), "--n-envs", str(trial.n_envs)]
    if trial.conf_file is not None:
        argv += ["--conf-file", trial.conf_file]
    if residual is not None:
        argv += ["--residual", residual, "--residual-scale", str(trial.residual_scale)]
    if trial.env_kwargs:
        argv += ["--env-kwargs", *(f"{key}:{value!r}" for key, value in trial.env_kwargs.items())]
    return argv


def run_trial(trial: Trial, out: Path) -> dict[str, Any]:
    """Train (or resume) one trial with train.py's main; its record (finished or failed)."""
    import train

    torch_threads()
    if trial.run_dir(out).exists() and trains_afresh(trial, out):
        import shutil

        shutil.rmtree(trial.run_dir(out))
    argv = train_argv(trial, out)
    if trial.run_dir(out).exists() and "--resume" not in argv:  # a folder without a checkpoint: start over
        import shutil

        shutil.rmtree(trial.run_dir(out))
    errors = io.StringIO()
    started = time.perf_counter()
    with contextlib.redirect_stderr(Tee(errors, sys.stderr)):
        try:
            status = train.main(argv)
        except Exception as err:  # the campaign goes on; the report marks the trial
            status, _ = 1, errors.write(f"{type(err).__name__}: {err}\n")
    elapsed = time.perf_counter() - started
    config = read_record(trial.run_dir(out) / "config.yml") or {}
    record = {
        "status": "finished" if status == 0 else "failed",
        "error": None if status == 0 else (errors.getvalue().strip().splitlines() or [f"exit {status}"])[-1],
        "wall_time_s": round(elapsed, 1),
        "timesteps": _timesteps(trial.run_dir(out)),
        "timesteps_planned": config.get("n_timesteps_rounded") or config.get("n_timesteps"),
        "run_dir": str(trial.run_dir(out).relative_to(out)),
        "machine": machine(),
        "spec": trial.spec(),
    }
    write_yaml(trial.record_path(out), record)
    return record


class Tee(io.TextIOBase):
    """Write to two streams (the trial's captured errors and the worker's stderr)."""

    def __init__(self, *streams: Any):
        self.streams = streams

    def write(self, text: str) -> int:
        for stream in self.streams:
            stream.write(text)
        return len(text)

    def flush(self) -> None:
        for stream in self.streams:
            stream.flush()


def _timesteps(run_dir: Path) -> int | None:
    """Timesteps of the saved model (SB3 stores them in model.zip's data)."""
    import zipfile

    try:
        with zipfile.ZipFile(run_dir / "model.zip") as archive:
            return int(json.loads(archive.read("data"))["num_timesteps"])
    except (OSError, KeyError, ValueError, zipfile.BadZipFile):
        return None


def machine() -> str:
    import platform

    return f"{platform.node()}: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs"


# ---------------------------------------------------------------- Ray


def init_ray(address: str | None, cpus: int | None = None) -> None:
    """Join the cluster at `address`, or start Ray inside this process: no dashboard, a small object
    store, at most the machine's cores, every worker with WORKER_ENV."""
    import logging

    import ray

    if ray.is_initialized():
        return
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # an embedded Ray reports nothing anywhere
    runtime_env = {"env_vars": dict(WORKER_ENV)}
    if address:
        ray.init(address=address, runtime_env=runtime_env, logging_level=logging.WARNING, log_to_driver=True)
        return
    ray.init(
        num_cpus=min(cpus or os.cpu_count() or 1, os.cpu_count() or 1),
        include_dashboard=False,
        object_store_memory=OBJECT_STORE_BYTES,
        runtime_env=runtime_env,
        logging_level=logging.WARNING,
        configure_logging=True,
        log_to_driver=True,
    )


def train_trainable(config: dict[str, Any]) -> dict[str, Any]:
    """The Ray Tune trainable: one trial through train.py."""
    trial = Trial(**config["trial"])
    record = run_trial(trial, Path(config["out"]))
    return {"finished": record["status"] == "finished", "timesteps": record["timesteps"] or 0}


def run_trials(trials: list[Trial], out: Path, cpus_per_trial: float, max_concurrent: int, verbose: int) -> None:
    """Every trial as a Ray Tune trial (a grid over the trial specs); failures are recorded, not raised."""
    from ray import tune

    if not trials:
        return
    tuner = tune.Tuner(
        tune.with_resources(train_trainable, {"cpu": cpus_per_trial}),
        # an absolute folder: Tune runs each trial in a working directory of its own
        param_space={"out": str(out.resolve()), "trial": tune.grid_search([trial.spec() for trial in trials])},
        tune_config=tune.TuneConfig(max_concurrent_trials=max_concurrent or None),
        run_config=tune.RunConfig(
            name=f"campaign-{int(time.time())}",
            storage_path=str((out / "ray").resolve()),
            verbose=verbose,
            failure_config=tune.FailureConfig(max_failures=0, fail_fast=False),
        ),
    )
    tuner.fit()
    for trial in trials:  # a worker killed mid-trial leaves no record: say so, the rerun resumes it
        if read_record(trial.record_path(out)) is None:
            print(f"trial {trial.name} did not finish (its worker stopped); rerun to resume it", file=sys.stderr)


# ---------------------------------------------------------------- scoring


@dataclass(frozen=True)
class Scoring:
    """One controller on one test set: a baseline, or a finished trial's agent."""

    env_id: str
    test_set: TestSet
    controller: str  # the baseline's name, or the trial's label (its algo, or its variant's label)
    trial: Trial | None = None

    def path(self, out: Path) -> Path:
        label = self.controller if self.trial is None else f"{safe(self.controller)}__seed{self.trial.seed}"
        return out / "scores" / stem(self.env_id) / self.test_set.name / f"{label}.json"

    def fingerprint(self, out: Path) -> str:
        parts: dict[str, Any] = {
            "env": self.env_id,
            "test_set": asdict(self.test_set),
            "controller": self.controller,
            "code": code_digest(),
        }
        if self.trial is not None:
            record = read_record(self.trial.record_path(out)) or {}
            parts["trial"] = self.trial.spec()
            parts["agent"] = [_file_stamp(out / record.get("run_dir", "") / name) for name in AGENT_FILES]
        return hashlib.sha256(json.dumps(parts, sort_keys=True, default=str).encode()).hexdigest()[:16]


#: The packages and modules whose code decides a score: a change there (a plant, a baseline's law, how a trained agent
#: is loaded and fed its observation) rescores.
SCORED_CODE = (
    "envs",
    "baselines",
    "agents/sb3.py",
    "agents/residual.py",
    "agents/evaluation.py",
    "agents/scoreboard.py",
    "evaluate.py",
)


REPO_ROOT = Path(__file__).resolve().parents[1]


@functools.cache
def code_digest(root: Path = REPO_ROOT, packages: tuple[str, ...] = SCORED_CODE) -> str:
    """A digest of the scored code's source (`SCORED_CODE`), so a score from older code is not reused."""
    digest = hashlib.sha256()
    for package in packages:
        paths = [root / package] if package.endswith(".py") else sorted((root / package).rglob("*.py"))
        for path in paths:
            digest.update(str(path.relative_to(root)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


AGENT_FILES = ("best_model.zip", "model.zip", "best_vecnormalize.pkl", "vecnormalize.pkl")


def _file_stamp(path: Path) -> list[Any]:
    try:
        stat = path.stat()
    except OSError:
        return [path.name, None]
    return [path.name, stat.st_size, stat.st_mtime_ns]


def scorings_of(suite: Suite, out: Path) -> list[Scoring]:
    """Every listed baseline and every finished trial's agent on every test set of its env."""
    items = []
    for plan in suite.envs:
        finished = [t for t in trials_of(Suite(suite.name, (plan,))) if is_finished(t, out)]
        for test_set in plan.test_sets:
            items += [Scoring(plan.env_id, test_set, name) for name in reference_and_baselines(plan)]
            items += [Scoring(plan.env_id, test_set, t.controller, t) for t in finished]
    return items


def reference_and_baselines(plan: EnvPlan) -> tuple[str, ...]:
    """The plan's baselines with the env's score reference first (the score needs it)."""
    reference = env_score(plan.env_id).reference
    return tuple(dict.fromkeys(([reference] if reference else []) + list(plan.baselines)))


def env_score(env_id: str) -> Any:
    import importlib

    import envs

    return importlib.import_module(envs.ENVIRONMENTS[env_id][0].split(":")[0]).SCORE


def is_scored(item: Scoring, out: Path) -> bool:
    try:
        saved = json.loads(item.path(out).read_text())
    except (OSError, ValueError):
        return False
    return saved.get("fingerprint") == item.fingerprint(out)


def score_one(item: Scoring, out: Path) -> dict[str, Any]:
    """Run one controller on its test set's episodes (evaluate.py's code path) and save the result."""
    from agents.scoreboard import baseline_spec, run_scoreboard

    torch_threads()
    if item.trial is None:
        spec = baseline_spec(item.env_id, item.controller)
    else:
        from evaluate import agent_spec

        record = read_record(item.trial.record_path(out)) or {}
        spec = agent_spec(item.env_id, item.controller, str(out / record["run_dir"]), "cpu", item.test_set.env_kwargs)
    board = run_scoreboard(
        item.env_id, [spec], item.test_set.episodes, item.test_set.seed, item.test_set.env_kwargs, record=False
    )
    result = board.scores[0]
    saved = {
        "fingerprint": item.fingerprint(out),
        "env_id": item.env_id,
        "test_set": item.test_set.name,
        "controller": item.controller,
        "training_seed": None if item.trial is None else item.trial.seed,
        "privileged": result.privileged,
        "seed": item.test_set.seed,
        "returns": result.result.returns.tolist(),
        "metrics": {name: np.asarray(values, dtype=float).tolist() for name, values in result.result.metrics.items()},
        "env_overrides": {k: repr(v) for k, v in result.env_overrides.items()},
    }
    write_text(item.path(out), json.dumps(saved, allow_nan=True))
    return saved


def torch_threads() -> None:
    for key, value in WORKER_ENV.items():
        os.environ[key] = value
    import torch

    torch.set_num_threads(1)


def run_scorings(items: list[Scoring], out: Path, progress: bool) -> list[str]:
    """Score every item as a Ray task (one CPU each); the errors of the ones that failed."""
    import ray
    from tqdm import tqdm

    if not items:
        return []
    remote = ray.remote(num_cpus=1)(_score_task)
    pending = {remote.remote(item, str(out)): item for item in items}
    errors = []
    with tqdm(total=len(pending), desc="scoring", unit="controller", disable=not progress, file=sys.stdout) as bar:
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            item = pending.pop(done[0])
            error = ray.get(done[0])
            if error:
                errors.append(f"{item.env_id} {item.test_set.name} {item.controller}: {error}")
            bar.update(1)
    return errors


def _score_task(item: Scoring, out: str) -> str | None:
    try:
        score_one(item, Path(out))
    except Exception as err:  # recorded for the report; the campaign goes on
        return f"{type(err).__name__}: {err}".splitlines()[0]
    return None
