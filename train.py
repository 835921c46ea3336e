"""Train a PPO, SAC, RecurrentPPO, TQC or CrossQ agent on a chassis-gym env, then score it against the baselines.

    python train.py                                   # PPO on chassis/Traction-v0, short budget
    python train.py --algo sac -n 200000 --seed 3 -P
    python train.py --env-kwargs surface:'snow' duration:2.0
    python train.py --resume logs/ppo/chassis_Traction-v0_1 -n 1000000

Flags follow rl-baselines3-zoo. Hyperparameters come from configs/<algo>.yml keyed by env id.
The env runs as one native batched vector env behind an SB3 VecEnv adapter. A run folder
LOG/<algo>/<env>_<k>/ receives config.yml (the resolved configuration), model.zip and
vecnormalize.pkl (final), best_model.zip and best_vecnormalize.pkl (best periodic evaluation),
evaluations.csv (every periodic evaluation: timesteps, mean return, metric means),
TensorBoard logs (when tensorboard is installed: pip install -e ".[tensorboard]") and the
final scoreboard. Every file is written atomically. Ctrl-C or SIGTERM stops after the current
step and saves a checkpoint that --resume continues (a second one stops at once, unsaved).
A user error prints one line on stderr and exits with status 2, before any work.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import math
import signal
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, NoReturn

import numpy as np
import yaml

import envs  # noqa: F401  (registers the environments)
from agents.cli import (
    ALGORITHM_NAMES,
    EXIT_INTERRUPTED,
    CliError,
    OneLineParser,
    add_env_kwargs_flag,
    add_progress_flags,
    check_device,
    check_env_kwargs,
    check_output_folder,
    check_seed_range,
    count_or_config,
    given_options,
    load_run_config,
    report,
    seed_type,
    set_signal_handlers,
    sigterm_as_interrupt,
    want_progress,
)
from agents.curriculum import (
    STAGE_SEED_STRIDE,
    CurriculumError,
    Stage,
    curriculum_callback,
    parse_curriculum,
    stage_kwargs,
)

DEFAULT_ENV = "chassis/Traction-v0"
#: Training-env seed offset per resume (env i of a k-times resumed run: seed + k·stride + i).
RESUME_SEED_STRIDE = 100_000
#: Seed of the periodic evaluation's episode 0 (the same episodes at every evaluation).
EVAL_SEED = 500
TENSORBOARD_HINT = 'pip install -e ".[tensorboard]"'


class Interrupted(Exception):
    """Training was stopped by SIGINT or SIGTERM (its messages are printed already)."""


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="train.py", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        "--algo",
        choices=ALGORITHM_NAMES,
        default="ppo",
        help="algorithm: ppo, sac (stable-baselines3), ppo_lstm (RecurrentPPO), tqc, crossq (sb3-contrib) "
        "(default: %(default)s)",
    )
    parser.add_argument("--env", default=DEFAULT_ENV, help="environment id (default: %(default)s)")
    parser.add_argument(
        "-n",
        "--n-timesteps",
        type=count_or_config,
        default=-1,
        help="total timesteps (default: the config's n_timesteps)",
    )
    parser.add_argument(
        "--seed",
        type=seed_type,
        default=0,
        help="seed of the agent and of training env 0; env i uses seed+i (default: %(default)s)",
    )
    parser.add_argument(
        "--n-envs", type=count_or_config, default=-1, help="batched envs (default: the config's n_envs)"
    )
    parser.add_argument("-c", "--conf-file", default=None, help="hyperparameter YAML (default: configs/<algo>.yml)")
    add_env_kwargs_flag(parser)
    parser.add_argument(
        "--eval-freq",
        type=int,
        default=50_000,
        help="evaluate every N timesteps and keep the best model; <= 0 disables (default: %(default)s)",
    )
    parser.add_argument(
        "--eval-episodes", type=int, default=16, help="episodes per periodic evaluation (default: %(default)s)"
    )
    parser.add_argument(
        "--score-episodes",
        type=int,
        default=32,
        help="episodes of the final scoreboard; 0 skips it (default: %(default)s)",
    )
    parser.add_argument(
        "--score-seed",
        type=seed_type,
        default=1000,
        help="seed of the final scoreboard's episode 0 (default: %(default)s)",
    )
    parser.add_argument(
        "--time-budget",
        type=float,
        default=None,
        metavar="SECONDS",
        help="stop training after this wall-clock time (model saved as at the end); default: none",
    )
    parser.add_argument(
        "--checkpoint-freq",
        type=int,
        default=0,
        metavar="N",
        help="also save model.zip and vecnormalize.pkl every N timesteps, so a run killed without a signal "
        "(power loss, a cluster pre-emption) resumes from there with --resume; <= 0: only at the end and on a "
        "signal (default: %(default)s)",
    )
    parser.add_argument("-f", "--log-folder", default="logs", help="root of the run folders (default: %(default)s)")
    parser.add_argument("--device", default="cpu", help="torch device: cpu, cuda or auto (default: %(default)s)")
    add_progress_flags(parser, "training steps and of the scoreboard's episodes")
    parser.add_argument(
        "--tensorboard-log",
        default=None,
        metavar="DIR",
        help=f"TensorBoard logs in DIR/<run name>_1; needs {TENSORBOARD_HINT} (default: RUN_DIR/tb when installed)",
    )
    parser.add_argument(
        "--resume",
        default=None,
        metavar="RUN_DIR",
        help="continue the run in RUN_DIR (its config, model and statistics); the flags its config.yml records "
        "(--algo, --env, --seed, --n-envs, --env-kwargs, -c, --residual, --residual-scale, -f) may only repeat its "
        "values; -n sets a new budget",
    )
    parser.add_argument(
        "--residual",
        default=None,
        metavar="BASELINE",
        help="train a residual agent: a correction added to this baseline's action (default: a plain agent)",
    )
    parser.add_argument(
        "--residual-scale",
        type=float,
        default=0.1,
        help="range of the residual correction, a fraction of ±1 (default: %(default)s)",
    )
    return parser


def new_run_dir(log_folder: str, algo: str, env_id: str) -> Path:
    """LOG/<algo>/<env>_<k>, the first k whose name is free (a dangling link takes it too: mkdir cannot pass it)."""
    root = Path(log_folder) / algo
    stem = env_id.replace("/", "_")
    k = 1
    while (root / f"{stem}_{k}").exists() or (root / f"{stem}_{k}").is_symlink():
        k += 1
    return root / f"{stem}_{k}"


def claim_run_dir(proposed: Path) -> Path:
    """Create the new run's folder: `proposed` (resolve_run's), or, where another train.py started into the same
    log folder has taken it since, the next number up (mkdir fails on a folder that exists, so two runs started at
    once never share one; a parent another run's cleanup removed meanwhile is made again)."""
    stem, first = proposed.name.rsplit("_", 1)
    k = int(first)
    while True:
        path = proposed.parent / f"{stem}_{k}"
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.mkdir()
            return path
        except FileExistsError:
            k += 1
        except FileNotFoundError:
            continue
        except OSError as err:
            raise CliError(f"--log-folder: cannot create the run folder {path}: {err.strerror}") from None


@contextlib.contextmanager
def run_folder(run: dict[str, Any], resume: bool) -> Iterator[None]:
    """Claim a new run's folder (run["run_dir"] then names it; a resumed run keeps its own); where the new run
    fails before it holds a file, that folder and the parents claiming it created are removed again."""
    if resume:
        yield
        return
    proposed = Path(run["run_dir"])
    existed = next(p for p in proposed.parents if p.is_dir())
    claimed: Path | None = None
    try:
        claimed = claim_run_dir(proposed)
        run["run_dir"] = str(claimed)
        yield
    except BaseException:
        with contextlib.suppress(OSError):  # a folder that holds files, or another run's folder, stays
            for folder in (claimed, *claimed.parents) if claimed else proposed.parents:
                if folder == existed:
                    break
                folder.rmdir()
        raise


RUN_KEYS = {"algo", "env", "seed", "n_envs", "n_timesteps", "env_kwargs", "hyperparams"}
#: Keys of a hyperparameter entry that config.yml records apart from its `hyperparams`.
RECORDED_APART = ("env_kwargs", "n_envs", "n_timesteps")
#: Flags that config.yml fixes: with --resume they must be left out or equal the run's values.
#: The rest may change on every resume: they say how this session runs, not what the run is
#: (-n the budget, evaluation, scoreboard, --time-budget, --device, progress, TensorBoard folder).
RESUME_FIXED = ("algo", "env", "seed", "n_envs", "env_kwargs", "conf_file", "residual", "residual_scale", "log_folder")


def resolve_run(args: argparse.Namespace, given: set[str]) -> dict[str, Any]:
    """The run's configuration: from config.yml when resuming, else from the hyperparameter
    file. `given`: the dests of the flags on the command line (checked against a resumed run)."""
    from agents.sb3 import ConfigError, load_hyperparams

    if args.resume:
        return resumed_run(args, given)
    try:
        hyperparams = load_hyperparams(args.algo, args.env, args.conf_file, residual=args.residual is not None)
    except ConfigError as err:
        raise CliError(str(err)) from None
    env_kwargs = {**(hyperparams.pop("env_kwargs", None) or {}), **args.env_kwargs}
    n_envs = args.n_envs if args.n_envs > 0 else int(hyperparams.pop("n_envs", 16))
    hyperparams.pop("n_envs", None)
    n_timesteps = args.n_timesteps if args.n_timesteps > 0 else int(float(hyperparams.pop("n_timesteps", 100_000)))
    hyperparams.pop("n_timesteps", None)
    check_output_folder(args.log_folder, "--log-folder")
    return {
        "algo": args.algo,
        "env": args.env,
        "seed": args.seed,
        "n_envs": n_envs,
        "n_timesteps": n_timesteps,
        "env_kwargs": env_kwargs,
        "hyperparams": hyperparams,
        "residual": None if args.residual is None else {"baseline": args.residual, "scale": args.residual_scale},
        "run_dir": str(new_run_dir(args.log_folder, args.algo, args.env)),
    }


def resumed_run(args: argparse.Namespace, given: set[str]) -> dict[str, Any]:
    """The configuration of the run in --resume RUN_DIR, checked to be continuable and not
    contradicted by a flag in `given`."""
    run_dir = Path(args.resume)
    config_path = run_dir / "config.yml"
    if not config_path.is_file():
        raise CliError(f"--resume {run_dir}: no config.yml there (not a train.py run folder)")
    run = load_run_config(config_path, f"--resume {run_dir}")
    if not RUN_KEYS <= set(run) or not isinstance(run["hyperparams"], dict) or not isinstance(run["env_kwargs"], dict):
        raise CliError(f"--resume {run_dir}: config.yml lacks the keys train.py writes")
    check_resume_flags(args, given, run, run_dir)
    if not (run_dir / "model.zip").is_file():
        raise CliError(f"--resume {run_dir}: no model.zip checkpoint to continue from")
    if run["hyperparams"].get("normalize") not in (None, False) and not (run_dir / "vecnormalize.pkl").is_file():
        raise CliError(f"--resume {run_dir}: the run normalises observations but vecnormalize.pkl is missing")
    if args.n_timesteps > 0:
        run["n_timesteps"] = args.n_timesteps
    # A resumed run draws new training episodes instead of replaying the first ones.
    run["resumed"] = int(run.get("resumed", 0)) + 1
    run["run_dir"] = str(run_dir)
    return run


def as_saved(value: Any) -> Any:
    """`value` as config.yml gives it back: YAML has no tuples, they come back as lists."""
    if isinstance(value, (list, tuple)):
        return [as_saved(item) for item in value]
    if isinstance(value, dict):
        return {key: as_saved(item) for key, item in value.items()}
    return value


def refuse_change(run_dir: Path, flag: str, value: object, theirs: object) -> NoReturn:
    """The one-line error of a flag that would change what a resumed run is."""
    raise CliError(
        f"--resume {run_dir}: {flag} {value} differs from the run's {theirs}; "
        f"a resumed run keeps the configuration its config.yml records (leave {flag} out)"
    )


def check_resume_flags(args: argparse.Namespace, given: set[str], run: dict[str, Any], run_dir: Path) -> None:
    """Resuming continues the run as config.yml records it, so a flag of RESUME_FIXED given
    with another value is an error rather than silently ignored; the run's own value is fine."""
    from agents.residual import residual_spec_of

    # Validated even when no flag needs it, so a malformed entry fails here, before any work.
    spec = residual_spec_of(run.get("residual"), str(run_dir / "config.yml"))
    recorded = {
        "algo": run["algo"],
        "env": run["env"],
        "seed": run["seed"],
        "n_envs": run["n_envs"],
        "residual": spec.baseline if spec else None,
        "residual_scale": spec.scale if spec else None,
    }
    for dest in sorted(given & recorded.keys(), key=RESUME_FIXED.index):
        if getattr(args, dest) != recorded[dest]:
            theirs = "none (a plain agent)" if recorded[dest] is None else recorded[dest]
            refuse_change(run_dir, "--" + dest.replace("_", "-"), getattr(args, dest), theirs)
    if "env_kwargs" in given:
        check_resume_env_kwargs(args.env_kwargs, run["env_kwargs"], run_dir)
    if "conf_file" in given:
        check_resume_conf_file(args.conf_file, run, run_dir)
    root = run_dir.resolve().parent.parent  # RUN_DIR is LOG/<algo>/<env>_<k>
    if "log_folder" in given and Path(args.log_folder).resolve() != root:
        refuse_change(run_dir, "--log-folder", args.log_folder, f"{root} (the log folder it is in)")


def check_resume_env_kwargs(env_kwargs: dict[str, Any], recorded: dict[str, Any], run_dir: Path) -> None:
    """Each keyword given must be one the run was trained with, with the same value (the
    keywords not given keep the run's values, as a new run merges them over its config's)."""
    for key, value in as_saved(env_kwargs).items():
        if key not in recorded or recorded[key] != value:
            theirs = f"{key}:{recorded[key]!r}" if key in recorded else f"env default ({key} not in its env_kwargs)"
            refuse_change(run_dir, "--env-kwargs", f"{key}:{env_kwargs[key]!r}", theirs)


def check_resume_conf_file(conf_file: str, run: dict[str, Any], run_dir: Path) -> None:
    """The file's hyperparameters for the run's algo and env must be the ones the run recorded."""
    from agents.sb3 import ConfigError, load_hyperparams

    try:
        entry = load_hyperparams(run["algo"], run["env"], conf_file)
    except ConfigError as err:
        raise CliError(str(err)) from None
    ours = as_saved({key: value for key, value in entry.items() if key not in RECORDED_APART})
    theirs = run["hyperparams"]
    differ = sorted(key for key in ours.keys() | theirs.keys() if ours.get(key, ...) != theirs.get(key, ...))
    if differ:
        more = f"; {len(differ) - 3} more" if len(differ) > 3 else ""  # one line, not the whole file
        shown = [f"{key}: {hyperparameter(ours, key)}" for key in differ[:3]]
        recorded = [f"{key}: {hyperparameter(theirs, key)}" for key in differ[:3]]
        refuse_change(run_dir, "--conf-file", f"{conf_file} ({'; '.join(shown)}{more})", "; ".join(recorded))


def hyperparameter(hyperparams: dict[str, Any], key: str) -> str:
    return repr(hyperparams[key]) if key in hyperparams else "not set"


def residual_spec(run: dict[str, Any]) -> Any:
    """The run's `agents.residual.ResidualSpec`, or None for a plain agent; CliError if the
    residual entry of a resumed run's config.yml is incomplete."""
    from agents.residual import residual_spec_of

    return residual_spec_of(run.get("residual"), str(Path(run["run_dir"]) / "config.yml"))


def record_evaluation(path: Path, timesteps: int, mean_return: float, metrics: dict[str, np.ndarray]) -> None:
    """Add a periodic evaluation's row to evaluations.csv (timesteps, mean return, each metric's mean over
    its finite episodes): the learning curve, for sample-efficiency plots. Rewritten atomically."""
    import csv
    import io

    from agents.sb3 import atomic_write

    means = {k: float(np.nanmean(v)) if np.isfinite(v).any() else float("nan") for k, v in metrics.items()}
    row = {"timesteps": timesteps, "mean_return": mean_return, **means}
    rows = list(csv.DictReader(io.StringIO(path.read_text()))) if path.is_file() else []
    rows.append(row)
    columns = list(dict.fromkeys(key for r in rows for key in r))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, columns, restval="nan")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write(path, lambda p: Path(p).write_text(buffer.getvalue()))


def make_callback(run: dict[str, Any], venv: Any, eval_freq: int, eval_episodes: int) -> Any:
    """Periodic deterministic evaluation on fixed seeds; keeps the best model and its statistics."""
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import unwrap_vec_normalize, unwrap_vec_wrapper

    from agents.evaluation import rollout
    from agents.sb3 import AgentController, HiddenObservations, atomic_write, save_agent
    from agents.scoreboard import make_eval_env

    run_dir = Path(run["run_dir"])
    try:  # reset on the evaluation seeds now: a keyword that fails only at reset fails before training
        eval_env = make_eval_env(run["env"], eval_episodes, run["env_kwargs"])
        eval_env.reset(seed=EVAL_SEED)
    except (ValueError, TypeError) as err:
        raise CliError(f"invalid env kwargs for {run['env']}: {err}") from None
    if residual_spec(run) is not None:
        from agents.residual import ResidualVectorEnv

        eval_env = ResidualVectorEnv(eval_env, run["env"], residual_spec(run))

    best_path = run_dir / "best.yml"
    hiding = unwrap_vec_wrapper(venv, HiddenObservations)  # the columns training hides, hidden here too
    hidden = None if hiding is None else hiding.columns

    class EvalCallback(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            # A resumed run keeps the best score so far, so a worse model cannot replace it.
            saved = yaml.safe_load(best_path.read_text()) if best_path.is_file() else None
            self.best = float(saved["mean_return"]) if isinstance(saved, dict) else -np.inf
            self.next_eval = eval_freq

        def _on_training_start(self) -> None:
            self.next_eval = (self.model.num_timesteps // eval_freq + 1) * eval_freq

        def _on_step(self) -> bool:
            if self.num_timesteps < self.next_eval:
                return True
            self.next_eval += eval_freq
            stats = unwrap_vec_normalize(venv)
            controller = AgentController(
                "agent",
                self.model,
                stats.obs_rms if stats and stats.norm_obs else None,
                stats.clip_obs if stats else 10.0,
                stats.epsilon if stats else 1e-8,
                hidden,
            )
            result = rollout(eval_env, controller, seed=EVAL_SEED)
            mean_return = float(np.mean(result.returns))
            record_evaluation(run_dir / "evaluations.csv", int(self.num_timesteps), mean_return, result.metrics)
            self.logger.record("eval/mean_return", mean_return)
            for key, values in result.metrics.items():
                if np.isfinite(values).any():
                    self.logger.record(f"eval/{key}", float(np.nanmean(values)))
            if mean_return > self.best:
                self.best = mean_return
                save_agent(self.model, venv, run_dir, prefix="best_")
                record = {"mean_return": mean_return, "timesteps": int(self.num_timesteps)}
                atomic_write(best_path, lambda p: Path(p).write_text(yaml.safe_dump(record)))
            return True

    return EvalCallback()


class SignalStop:
    """The SIGINT / SIGTERM handler during training. The first signal asks training to stop
    once the current env step is complete and counted (a callback returns False): an
    exception raised at an arbitrary point could leave VecNormalize's statistics one batch
    ahead of the model's timesteps. A second signal stops at once, without saving."""

    def __init__(self) -> None:
        self.signum: int | None = None

    def __call__(self, signum: int, frame: Any) -> None:
        if self.signum is not None:
            raise KeyboardInterrupt
        self.signum = signum
        name = signal.Signals(signum).name
        print(
            f"\n{name}: stopping after this step to save a checkpoint; another stops at once, unsaved", file=sys.stderr
        )

    def callback(self) -> Any:
        from stable_baselines3.common.callbacks import BaseCallback

        stop = self

        class StopOnSignal(BaseCallback):
            def _on_step(self) -> bool:
                return stop.signum is None

        return StopOnSignal()


def progress_bar_callback(total: int) -> Any:
    """SB3's tqdm + rich progress bar (steps, steps/s, ETA), counting to the rounded-up budget
    (SB3's own counts to the requested one and ends past 100 %)."""
    from stable_baselines3.common import callbacks

    class ProgressBar(callbacks.ProgressBarCallback):
        def _on_training_start(self) -> None:
            self.pbar = callbacks.tqdm(total=total, unit="step")

    return ProgressBar()


def checkpoint_callback(run_dir: Path, venv: Any, every: int) -> Any:
    """Save the model and its normalisation statistics every `every` timesteps (atomically, as at the end)."""
    from stable_baselines3.common.callbacks import BaseCallback

    from agents.sb3 import save_agent

    class Checkpoint(BaseCallback):
        def _on_training_start(self) -> None:
            self.next_save = (self.model.num_timesteps // every + 1) * every

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next_save:
                self.next_save += every
                save_agent(self.model, venv, run_dir)
            return True

    return Checkpoint()


def time_budget_callback(seconds: float) -> Any:
    """Stops training once `seconds` of wall-clock time have passed (checked every step)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class TimeBudget(BaseCallback):
        def _on_training_start(self) -> None:
            self.deadline = time.perf_counter() + seconds

        def _on_step(self) -> bool:
            return time.perf_counter() < self.deadline

    return TimeBudget()


def collection_size(model: Any) -> tuple[int, int, str, str] | None:
    """SB3 checks the budget only between collections: PPO collects a rollout of n_envs ×
    n_steps timesteps, SAC n_envs × train_freq. (n_envs, per env, name, legend); None when SAC
    collects whole episodes (a count no one can tell in advance)."""
    from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
    from stable_baselines3.common.type_aliases import TrainFrequencyUnit

    if isinstance(model, OnPolicyAlgorithm):
        return model.n_envs, model.n_steps, "rollout", "n_envs × n_steps"
    if model.train_freq.unit == TrainFrequencyUnit.STEP:
        return model.n_envs, model.train_freq.frequency, "collection", "n_envs × train_freq"
    return None


def planned_timesteps(model: Any, target: int) -> tuple[int | None, str]:
    """The timestep count training will end at (None if unknown) and, when that is not
    `target`, why: e.g. "2,048 rounded up to one rollout of 64 × 128 (n_envs × n_steps)"."""
    start = model.num_timesteps
    size = collection_size(model)
    if start >= target:
        return start, ""
    if size is None:
        return None, f"{target:,} may be exceeded: SAC collects whole episodes (train_freq {model.train_freq})"
    n_envs, per_env, name, legend = size
    count = math.ceil((target - start) / (n_envs * per_env))
    planned = start + count * n_envs * per_env
    if planned == target:
        return planned, ""
    counted = f"one {name}" if count == 1 else f"{count:,} {name}s"
    after = f" after the {start:,} already trained" if start else ""
    return planned, f"{target:,} rounded up to {counted} of {n_envs} × {per_env} ({legend}){after}"


def training_env(run: dict[str, Any], resume: bool, stage: int) -> Any:
    """The training VecEnv on curriculum stage `stage` (its `hidden_observations` set to 0, VecNormalize'd when the
    run normalises, its statistics on resume; then VecFrameStack'ed when the entry stacks frames)."""
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.sb3 import ConfigError, frame_stack, hidden_observations, make_vec_env, normalize_kwargs, stacked

    run_dir = Path(run["run_dir"])
    try:
        norm = normalize_kwargs(run["hyperparams"].get("normalize", False))
        n_stack = frame_stack(run["hyperparams"])
        hidden = hidden_observations(run["hyperparams"])
        venv = make_vec_env(run["env"], run["n_envs"], *stage_setup(run, stage), residual_spec(run), hidden)
    except ConfigError as err:
        raise CliError(str(err)) from None
    if norm is None:
        return stacked(venv, n_stack)
    if not resume:
        return stacked(VecNormalize(venv, **norm), n_stack)
    try:
        return stacked(VecNormalize.load(str(run_dir / "vecnormalize.pkl"), venv), n_stack)
    except Exception as err:  # a corrupt or foreign pickle can raise almost anything
        raise CliError(f"--resume {run_dir}: vecnormalize.pkl cannot be loaded: {err}") from None


def curriculum(run: dict[str, Any]) -> tuple[Stage, ...]:
    """The run's curriculum stages (none for most entries)."""
    try:
        return parse_curriculum(run["hyperparams"].get("curriculum"))
    except CurriculumError as err:
        raise CliError(str(err)) from None


def stage_seed(run: dict[str, Any], stage: int) -> int:
    """Seed of training env 0 in curriculum stage `stage` (the run's own task is the stage after the last)."""
    return training_seed(run) + STAGE_SEED_STRIDE * stage


def stage_setup(run: dict[str, Any], stage: int) -> tuple[int, dict[str, Any]]:
    """(seed of training env 0, env keywords) of curriculum stage `stage`."""
    return stage_seed(run, stage), stage_kwargs(curriculum(run), stage, run["env_kwargs"])


def stage_env(run: dict[str, Any], stage: int) -> tuple[Any, int]:
    """Curriculum stage `stage`'s native vector env and the seed it was reset on."""
    from agents.sb3 import make_vector_env

    seed, env_kwargs = stage_setup(run, stage)
    return make_vector_env(run["env"], run["n_envs"], seed, env_kwargs, residual_spec(run)), seed


def check_stages(run: dict[str, Any], built: int) -> None:
    """Build and reset every curriculum stage's env and the run's own task's but `built` (the training env's)
    before training: a keyword or seed that fails only at a reset fails now, not at the stage change."""
    from agents.sb3 import ConfigError

    for k in range(len(curriculum(run)) + 1):
        if k != built:
            try:
                stage_env(run, k)[0].close()
            except ConfigError as err:
                raise CliError(f"curriculum stage {k}: {err}") from None


def check_curriculum(run: dict[str, Any], spaces: tuple[Any, Any]) -> None:
    """Each curriculum stage's keywords build the env with the run's observation and action `spaces` and leave
    what the agent observes and commands as the run's (`envs.observation_keywords`, whether a stage sets them or
    its scenario does)."""
    from envs import observation_overrides

    stages = curriculum(run)
    for k in range(len(stages)):
        env_kwargs = stage_kwargs(stages, k, run["env_kwargs"])
        try:
            theirs = check_env_kwargs(run["env"], env_kwargs)
        except CliError as err:
            raise CliError(f"curriculum stage {k}: {err}") from None
        mine, staged = (
            observation_overrides(run["env"], run["env_kwargs"]),
            observation_overrides(run["env"], env_kwargs),
        )
        changed = [key for key in mine if staged[key] != mine[key]]
        if changed or theirs != spaces:
            what = ", ".join(f"{key}={staged[key]!r} (the run's {mine[key]!r})" for key in changed) or "its spaces"
            raise CliError(
                f"curriculum stage {k}: {what} would change what the agent observes or commands; a stage may "
                "change the task, not the observation or the action"
            )
    if not stages:
        return
    if int(run["n_envs"]) > STAGE_SEED_STRIDE:
        raise CliError(f"a curriculum seeds each stage's envs {STAGE_SEED_STRIDE:,} apart: at most that many --n-envs")
    check_seed_range("--seed", stage_seed(run, len(stages)), int(run["n_envs"]))
    if stages[-1].until >= int(run["n_timesteps"]):
        print(
            f"note: the curriculum's stages take {stages[-1].until:,} timesteps of the run's {int(run['n_timesteps']):,}: "
            "it ends before the run trains on its own keywords"
        )


def training_seed(run: dict[str, Any]) -> int:
    """Seed of training env 0 (env i: + i); a resumed run draws new episodes."""
    return int(run["seed"]) + RESUME_SEED_STRIDE * int(run.get("resumed", 0))


def training_model(run: dict[str, Any], venv: Any, device: str, resume: bool, tensorboard: str | None) -> Any:
    """A new model from the run's hyperparameters, or the checkpoint of the run resumed."""
    from agents.sb3 import ALGORITHMS, ConfigError, build_model, load_model

    run_dir = Path(run["run_dir"])
    hyperparams = {k: v for k, v in run["hyperparams"].items() if k != "normalize"}
    try:
        if resume:
            algo = ALGORITHMS[run["algo"]]
            return load_model(algo, run_dir / "model.zip", env=venv, device=device, tensorboard_log=tensorboard)
        return build_model(run["algo"], venv, hyperparams, run["seed"], device, tensorboard)
    except ConfigError as err:
        raise CliError(str(err)) from None
    except Exception as err:  # a corrupt model.zip, or one of another env, can raise almost anything
        if not resume:
            raise
        raise CliError(f"--resume {run_dir}: model.zip cannot be continued: {err}") from None


def train(
    run: dict[str, Any],
    eval_freq: int,
    eval_episodes: int,
    progress: bool,
    device: str,
    resume: bool,
    time_budget: float | None = None,
    tensorboard_log: str | None = None,
    checkpoint_freq: int = 0,
) -> Path:
    """Build (or load) and train the run's agent; raises Interrupted after a signal."""
    from agents.sb3 import atomic_write, save_agent

    run_dir = Path(run["run_dir"])
    tensorboard = tensorboard_log or (str(run_dir / "tb") if tensorboard_installed() else None)
    stages = curriculum(run)
    first = len(stages) if resume else 0  # a resumed run switches to its timesteps' stage when training starts
    venv = training_env(run, resume, first)
    callbacks = [make_callback(run, venv, eval_freq, eval_episodes)] if eval_freq > 0 else []  # its env fails fast
    if stages:
        check_stages(run, first)
        callbacks.append(curriculum_callback(stages, venv, lambda k: stage_env(run, k), first))
    model = training_model(run, venv, device, resume, tensorboard)
    if time_budget is not None:
        callbacks.append(time_budget_callback(time_budget))
    if checkpoint_freq > 0:
        callbacks.append(checkpoint_callback(run_dir, venv, checkpoint_freq))
    planned, note = planned_timesteps(model, run["n_timesteps"])
    run["n_timesteps_rounded"] = planned
    atomic_write(run_dir / "config.yml", lambda p: Path(p).write_text(yaml.safe_dump(run, sort_keys=False)))
    if note:
        print(f"training to {planned:,} timesteps: {note}" if planned else f"training: {note}")
    if progress:
        callbacks.append(progress_bar_callback((planned or run["n_timesteps"]) - model.num_timesteps))
    started, start_steps = time.perf_counter(), model.num_timesteps
    tb_log_name = run_dir.name if tensorboard_log else "run"  # a shared folder names each run
    stopped_by = learn(model, run["n_timesteps"] - model.num_timesteps, callbacks, resume, tb_log_name)
    elapsed = time.perf_counter() - started
    save_agent(model, venv, run_dir)
    steps = model.num_timesteps
    if stopped_by is not None:
        print(f"\ninterrupted at {steps} timesteps; checkpoint saved, resume with: python train.py --resume {run_dir}")
        raise Interrupted
    rate = (steps - start_steps) / max(elapsed, 1e-9)
    done = f"{steps} timesteps in {elapsed:.0f} s ({rate:.0f} steps/s)"
    print(f"trained {run['algo']} on {run['env']}: {done} → {run_dir}")
    return run_dir


def learn(model: Any, remaining: int, callbacks: list[Any], resume: bool, tb_log_name: str) -> int | None:
    """model.learn with SignalStop as the SIGINT / SIGTERM handler; returns the signal that
    stopped it, or None. Raises Interrupted on a second signal."""
    stop = SignalStop()
    previous = set_signal_handlers(stop)
    try:
        if remaining > 0:
            callback = [*callbacks, stop.callback()]
            model.learn(remaining, callback=callback, reset_num_timesteps=not resume, tb_log_name=tb_log_name)
    except KeyboardInterrupt:
        print("\ninterrupted again: stopped at once, without saving a checkpoint", file=sys.stderr)
        raise Interrupted from None
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return stop.signum


def tensorboard_installed() -> bool:
    return importlib.util.find_spec("tensorboard") is not None


def score(run: dict[str, Any], episodes: int, seed: int, device: str, progress: bool = False) -> None:
    from agents.sb3 import load_agent
    from agents.scoreboard import (
        ControllerSpec,
        EnvConfigError,
        baseline_spec,
        markdown,
        run_scoreboard,
        write_scoreboard,
    )
    from baselines import baseline_names

    run_dir = Path(run["run_dir"])
    agent = load_agent(run["algo"], run_dir, device=device)
    factories = [baseline_spec(run["env"], name) for name in baseline_names(run["env"], listed_only=True)]
    spec = residual_spec(run)
    if spec is None:
        factories.append(ControllerSpec(run["algo"], lambda venv: agent))
    else:
        from agents.residual import ResidualController
        from baselines import make_baseline

        name = f"{run['algo']}_residual_{spec.baseline}"
        factories.append(
            ControllerSpec(
                name,
                lambda venv: ResidualController(
                    name, agent, make_baseline(run["env"], spec.baseline, venv), spec.scale
                ),
            )
        )
    try:
        board = run_scoreboard(run["env"], factories, episodes, seed, run["env_kwargs"], record=True, progress=progress)
    except EnvConfigError as err:
        raise CliError(f"{err} (the trained agent is saved in {run_dir})") from None
    write_scoreboard(board, run_dir / "scoreboard")
    print(markdown(board))


def check_arguments(args: argparse.Namespace, given: set[str]) -> None:
    """What the command line alone shows to be wrong."""
    if "residual_scale" in given and args.residual is None and not args.resume:
        raise CliError("--residual-scale scales a residual correction: give --residual BASELINE with it")
    if args.eval_episodes < 1 or args.score_episodes < 0:
        raise CliError("--eval-episodes must be >= 1 and --score-episodes >= 0")
    if args.time_budget is not None and not args.time_budget > 0:
        raise CliError(f"--time-budget must be a positive number of seconds, got {args.time_budget}")
    check_seed_range("--score-seed", args.score_seed, args.score_episodes)
    check_device(args.device)
    if args.tensorboard_log is not None:
        if not tensorboard_installed():
            raise CliError(f"--tensorboard-log needs the tensorboard package, not installed here: {TENSORBOARD_HINT}")
        check_output_folder(args.tensorboard_log, "--tensorboard-log")


def check_run(run: dict[str, Any], score_episodes: int) -> None:
    """The resolved run's env, seeds, residual baseline and output folder, before any work."""
    from baselines import baseline_env_overrides, baseline_names

    check_output_folder(run["run_dir"], "--resume" if run.get("resumed") else "--log-folder")
    check_seed_range("--seed", training_seed(run), int(run["n_envs"]))
    check_curriculum(run, check_env_kwargs(run["env"], run["env_kwargs"]))
    if residual_spec(run) is not None:
        try:
            residual_spec(run).check(run["env"])
        except ValueError as err:
            raise CliError(str(err)) from None
    for name in baseline_names(run["env"], listed_only=True) if score_episodes > 0 else ():
        overrides = baseline_env_overrides(run["env"], name)
        if overrides:  # the scoreboard runs this baseline on an env with its own keywords
            check_env_kwargs(run["env"], {**run["env_kwargs"], **overrides})


def main(argv: list[str] | None = None) -> int:
    from agents.scoreboard import WrittenThenInterrupted

    parser = build_parser()
    args = parser.parse_args(argv)
    given = given_options(parser, argv)
    run: dict[str, Any] = {}
    trained: Path | None = None  # the run folder, once training has ended and saved
    try:
        with sigterm_as_interrupt():
            check_arguments(args, given)
            run = resolve_run(args, given)
            check_run(run, args.score_episodes)
            progress = want_progress(args.progress)
            with run_folder(run, resume=bool(args.resume)):
                trained = train(
                    run,
                    args.eval_freq,
                    args.eval_episodes,
                    progress,
                    args.device,
                    resume=bool(args.resume),
                    time_budget=args.time_budget,
                    tensorboard_log=args.tensorboard_log,
                    checkpoint_freq=args.checkpoint_freq,
                )
            if args.score_episodes > 0:
                score(run, args.score_episodes, args.score_seed, args.device, progress)
    except CliError as err:
        return report("train.py", err)
    except Interrupted:
        return EXIT_INTERRUPTED
    except WrittenThenInterrupted:
        return report("train.py", f"interrupted after writing {run['run_dir']}/scoreboard", EXIT_INTERRUPTED)
    except KeyboardInterrupt:
        saved = f" (the trained model is saved in {trained}; no scoreboard written)" if trained else ""
        return report("train.py", f"interrupted{saved}", EXIT_INTERRUPTED)
    return 0


if __name__ == "__main__":
    sys.exit(main())
