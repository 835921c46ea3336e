"""Train a PPO or SAC agent on a chassis-gym env, then score it against the baselines.

    python train.py                                   # PPO on chassis/Traction-v0, short budget
    python train.py --algo sac -n 200000 --seed 3 -P
    python train.py --env-kwargs surface:'snow' duration:2.0
    python train.py --resume logs/ppo/chassis_Traction-v0_1 -n 1000000

Flags follow rl-baselines3-zoo. Hyperparameters come from configs/<algo>.yml keyed by env id.
The env runs as one native batched vector env behind an SB3 VecEnv adapter. A run folder
LOG/<algo>/<env>_<k>/ receives config.yml (the resolved configuration), model.zip and
vecnormalize.pkl (final), best_model.zip and best_vecnormalize.pkl (best periodic evaluation),
TensorBoard logs (when tensorboard is installed) and the final scoreboard. Every file is
written atomically; Ctrl-C or SIGTERM saves a checkpoint that --resume continues.
"""

from __future__ import annotations

import argparse
import importlib.util
import signal
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

import envs  # noqa: F401  (registers the environments)
from agents.cli import CliError, StoreDict, check_env_kwargs

DEFAULT_ENV = "chassis/Traction-v0"
#: Training-env seed offset per resume (env i of a k-times resumed run: seed + k·stride + i).
RESUME_SEED_STRIDE = 100_000


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--algo", choices=("ppo", "sac"), default="ppo", help="algorithm (default: %(default)s)")
    parser.add_argument("--env", default=DEFAULT_ENV, help="environment id (default: %(default)s)")
    parser.add_argument("-n", "--n-timesteps", type=int, default=-1, help="total timesteps (default: the config's n_timesteps)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the agent and of training env 0; env i uses seed+i (default: %(default)s)")
    parser.add_argument("--n-envs", type=int, default=-1, help="batched envs (default: the config's n_envs)")
    parser.add_argument("-c", "--conf-file", default=None, help="hyperparameter YAML (default: configs/<algo>.yml)")
    parser.add_argument("--env-kwargs", nargs="+", action=StoreDict, default={}, metavar="KEY:VALUE", help="env keywords as Python literals, e.g. surface:'snow'")
    parser.add_argument("--eval-freq", type=int, default=50_000, help="evaluate every N timesteps and keep the best model; <= 0 disables (default: %(default)s)")
    parser.add_argument("--eval-episodes", type=int, default=16, help="episodes per periodic evaluation (default: %(default)s)")
    parser.add_argument("--score-episodes", type=int, default=32, help="episodes of the final scoreboard; 0 skips it (default: %(default)s)")
    parser.add_argument("--score-seed", type=int, default=1000, help="seed of the final scoreboard's episode 0 (default: %(default)s)")
    parser.add_argument(
        "--time-budget", type=float, default=None, metavar="SECONDS", help="stop training after this wall-clock time (model saved as at the end); default: none"
    )
    parser.add_argument("-f", "--log-folder", default="logs", help="root of the run folders (default: %(default)s)")
    parser.add_argument("--device", default="cpu", help="torch device: cpu, cuda or auto (default: %(default)s)")
    parser.add_argument("-P", "--progress", action="store_true", help="show a progress bar")
    parser.add_argument("--resume", default=None, metavar="RUN_DIR", help="continue the run in RUN_DIR (its config, model and statistics)")
    parser.add_argument(
        "--residual", default=None, metavar="BASELINE", help="train a residual agent: a correction added to this baseline's action (default: a plain agent)"
    )
    parser.add_argument("--residual-scale", type=float, default=0.1, help="range of the residual correction, a fraction of ±1 (default: %(default)s)")
    return parser


def new_run_dir(log_folder: str, algo: str, env_id: str) -> Path:
    root = Path(log_folder) / algo
    stem = env_id.replace("/", "_")
    k = 1
    while (root / f"{stem}_{k}").exists():
        k += 1
    return root / f"{stem}_{k}"


def resolve_run(args: argparse.Namespace) -> dict[str, Any]:
    """The run's configuration: from config.yml when resuming, else from the hyperparameter file."""
    from agents.sb3 import ConfigError, load_hyperparams

    if args.resume:
        run_dir = Path(args.resume)
        config_path = run_dir / "config.yml"
        if not config_path.is_file():
            raise CliError(f"--resume {run_dir}: no config.yml there (not a train.py run folder)")
        try:
            run = yaml.safe_load(config_path.read_text())
        except yaml.YAMLError as err:
            raise CliError(f"--resume {run_dir}: config.yml is not valid YAML: {err}") from None
        if not isinstance(run, dict) or not {"algo", "env", "seed", "n_envs", "n_timesteps", "env_kwargs", "hyperparams"} <= set(run):
            raise CliError(f"--resume {run_dir}: config.yml lacks the keys train.py writes")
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
    try:
        hyperparams = load_hyperparams(args.algo, args.env, args.conf_file)
    except ConfigError as err:
        raise CliError(str(err)) from None
    env_kwargs = {**(hyperparams.pop("env_kwargs", None) or {}), **args.env_kwargs}
    n_envs = args.n_envs if args.n_envs > 0 else int(hyperparams.pop("n_envs", 16))
    hyperparams.pop("n_envs", None)
    n_timesteps = args.n_timesteps if args.n_timesteps > 0 else int(float(hyperparams.pop("n_timesteps", 100_000)))
    hyperparams.pop("n_timesteps", None)
    if Path(args.log_folder).exists() and not Path(args.log_folder).is_dir():
        raise CliError(f"--log-folder {args.log_folder} exists and is not a folder")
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


def residual_spec(run: dict[str, Any]) -> Any:
    """The run's `agents.residual.ResidualSpec`, or None for a plain agent."""
    from agents.residual import ResidualSpec

    residual = run.get("residual")
    return None if not residual else ResidualSpec(residual["baseline"], float(residual["scale"]))


def make_callback(run: dict[str, Any], venv: Any, eval_freq: int, eval_episodes: int) -> Any:
    """Periodic deterministic evaluation on fixed seeds; keeps the best model and its statistics."""
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.evaluation import rollout
    from agents.sb3 import AgentController, atomic_write, save_agent
    from agents.scoreboard import make_eval_env

    run_dir = Path(run["run_dir"])
    eval_env = make_eval_env(run["env"], eval_episodes, run["env_kwargs"])
    if residual_spec(run) is not None:
        from agents.residual import ResidualVectorEnv

        eval_env = ResidualVectorEnv(eval_env, run["env"], residual_spec(run))

    best_path = run_dir / "best.yml"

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
            stats = venv if isinstance(venv, VecNormalize) else None
            controller = AgentController(
                "agent", self.model, stats.obs_rms if stats and stats.norm_obs else None, stats.clip_obs if stats else 10.0, stats.epsilon if stats else 1e-8
            )
            result = rollout(eval_env, controller, seed=500)
            mean_return = float(np.mean(result.returns))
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


def interrupt_on_signals() -> dict[int, Any]:
    """Ctrl-C (SIGINT) and SIGTERM (schedulers, `kill`) both end training with a checkpoint.

    Python only raises KeyboardInterrupt on SIGINT if SIGINT was not ignored when it started,
    and a job started in the background of a non-interactive shell has it ignored: install the
    handler explicitly. Returns the previous handlers."""

    def stop(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    return {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}


def time_budget_callback(seconds: float) -> Any:
    """Stops training once `seconds` of wall-clock time have passed (checked every step)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class TimeBudget(BaseCallback):
        def _on_training_start(self) -> None:
            self.deadline = time.perf_counter() + seconds

        def _on_step(self) -> bool:
            return time.perf_counter() < self.deadline

    return TimeBudget()


def train(
    run: dict[str, Any], eval_freq: int, eval_episodes: int, progress: bool, device: str, resume: bool, time_budget: float | None = None
) -> Path:
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.sb3 import ALGORITHMS, ConfigError, atomic_write, build_model, make_vec_env, normalize_kwargs, save_agent

    run_dir = Path(run["run_dir"])
    hyperparams = dict(run["hyperparams"])
    try:
        norm = normalize_kwargs(hyperparams.pop("normalize", False))
    except ConfigError as err:
        raise CliError(str(err)) from None
    env_seed = run["seed"] + RESUME_SEED_STRIDE * int(run.get("resumed", 0))
    venv = make_vec_env(run["env"], run["n_envs"], env_seed, run["env_kwargs"], residual_spec(run))
    if norm is not None:
        venv = VecNormalize.load(str(run_dir / "vecnormalize.pkl"), venv) if resume else VecNormalize(venv, **norm)
    tensorboard = str(run_dir / "tb") if importlib.util.find_spec("tensorboard") else None
    if resume:
        model = ALGORITHMS[run["algo"]].load(run_dir / "model.zip", env=venv, device=device, tensorboard_log=tensorboard)
    else:
        try:
            model = build_model(run["algo"], venv, hyperparams, run["seed"], device, tensorboard)
        except ConfigError as err:
            raise CliError(str(err)) from None
        run_dir.mkdir(parents=True, exist_ok=True)
    atomic_write(run_dir / "config.yml", lambda p: Path(p).write_text(yaml.safe_dump(run, sort_keys=False)))
    remaining = run["n_timesteps"] - model.num_timesteps
    callbacks = [make_callback(run, venv, eval_freq, eval_episodes)] if eval_freq > 0 else []
    if time_budget is not None:
        callbacks.append(time_budget_callback(time_budget))
    started, start_steps = time.perf_counter(), model.num_timesteps
    previous = interrupt_on_signals()
    try:
        if remaining > 0:
            model.learn(remaining, callback=callbacks, progress_bar=progress, reset_num_timesteps=not resume, tb_log_name="run")
    except KeyboardInterrupt:
        save_agent(model, venv, run_dir)
        print(f"\ninterrupted at {model.num_timesteps} timesteps; checkpoint saved, continue with: python train.py --resume {run_dir}")
        raise SystemExit(130)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    elapsed = time.perf_counter() - started
    save_agent(model, venv, run_dir)
    print(f"trained {run['algo']} on {run['env']}: {model.num_timesteps} timesteps in {elapsed:.0f} s ({(model.num_timesteps - start_steps) / max(elapsed, 1e-9):.0f} steps/s) → {run_dir}")
    return run_dir


def score(run: dict[str, Any], episodes: int, seed: int, device: str) -> None:
    from agents.scoreboard import ControllerSpec, baseline_spec, markdown, run_scoreboard, write_scoreboard
    from agents.sb3 import load_agent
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
        factories.append(ControllerSpec(name, lambda venv: ResidualController(name, agent, make_baseline(run["env"], spec.baseline, venv), spec.scale)))
    board = run_scoreboard(run["env"], factories, episodes, seed, run["env_kwargs"], record=True)
    write_scoreboard(board, run_dir / "scoreboard")
    print(markdown(board))


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.eval_episodes < 1 or args.score_episodes < 0:
            raise CliError("--eval-episodes must be >= 1 and --score-episodes >= 0")
        if args.time_budget is not None and not args.time_budget > 0:
            raise CliError(f"--time-budget must be a positive number of seconds, got {args.time_budget}")
        run = resolve_run(args)
        check_env_kwargs(run["env"], run["env_kwargs"])
        if residual_spec(run) is not None:
            try:
                residual_spec(run).check(run["env"])
            except ValueError as err:
                raise CliError(str(err)) from None
        train(run, args.eval_freq, args.eval_episodes, args.progress, args.device, resume=bool(args.resume), time_budget=args.time_budget)
        if args.score_episodes > 0:
            score(run, args.score_episodes, args.score_seed, args.device)
    except CliError as err:
        print(f"train.py: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
