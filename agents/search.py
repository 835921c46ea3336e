"""Hyperparameter search for `leaderboard.py tune` (docs/leaderboard.md): Ray Tune with Optuna's TPE
sampler over a documented space per algorithm. Each sample trains through train.py with the env's
configs/<algo>.yml entry (or that of the file given with -c, its env_kwargs kept) overridden by the sampled
values, then is scored by the env's normalized score on the periodic-evaluation seeds (train.EVAL_SEED
onwards: never the leaderboard's test seeds). The best sample is written as an rl-baselines3-zoo YAML block,
with every sample's score recorded."""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import yaml

#: The search space per algorithm: what matters most for these envs' fast, continuous dynamics
#: (learning rate, horizon, batch, exploration width, network size). Values are rl-zoo keys.
NET_ARCHS = ("[64, 64]", "[128, 128]", "[256, 256]")
GAMMAS = (0.95, 0.98, 0.99, 0.995)
#: Optuna TPE's own default count of random samples before it models the scores.
STARTUP_TRIALS = 10


def gammas(base_gamma: float | None) -> list[float]:
    """The discounts searched: GAMMAS and the base block's own, which a search can always keep (a 500 Hz
    block's 0.999, a horizon of 2 s, is outside GAMMAS; adding it only where it is missing leaves the
    searches of other blocks as they were)."""
    return sorted({*GAMMAS, float(base_gamma)}) if base_gamma is not None else list(GAMMAS)


def space(algo: str, base_gamma: float | None = None) -> dict[str, Any]:
    from ray import tune

    common = {
        "learning_rate": tune.loguniform(1e-5, 3e-3),
        "gamma": tune.choice(gammas(base_gamma)),
        "net_arch": tune.choice(list(NET_ARCHS)),
        "log_std_init": tune.uniform(-2.0, 1.0),
    }
    if algo in ("ppo", "ppo_lstm"):
        return {
            **common,
            "n_steps": tune.choice([64, 128, 256, 512]),
            "batch_size": tune.choice([256, 512, 1024, 2048]),
            "n_epochs": tune.choice([3, 5, 10]),
            "gae_lambda": tune.uniform(0.8, 0.99),
            "clip_range": tune.choice([0.1, 0.2, 0.3]),
            "ent_coef": tune.loguniform(1e-8, 1e-2),
        }
    off_policy = {
        **common,
        "batch_size": tune.choice([128, 256, 512]),
        "train_freq": tune.choice([1, 4, 8]),
        "learning_starts": tune.choice([1000, 5000, 20000]),
    }
    if algo == "crossq":  # no target networks: nothing to average
        return off_policy
    return {**off_policy, "tau": tune.choice([0.005, 0.01, 0.02])}


def sampler(seed: int, startup_trials: int) -> Any:
    """Optuna's TPE: `startup_trials` random samples (its default 10), then samples where its model of the scores
    expects improvement."""
    import optuna

    return optuna.samplers.TPESampler(seed=seed, n_startup_trials=startup_trials)


def entry_with(base: dict[str, Any], sample: dict[str, Any]) -> dict[str, Any]:
    """The env's hyperparameter entry with a sample's values (net_arch and log_std_init into policy_kwargs)."""
    entry = dict(base)
    values = dict(sample)
    policy = f"dict(net_arch={values.pop('net_arch')}, log_std_init={values.pop('log_std_init'):.3f})"
    entry.update({k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in values.items()})
    entry["policy_kwargs"] = policy
    return entry


def search_trainable(config: dict[str, Any]) -> dict[str, float]:
    """One sample: train, then the mean normalized score on the evaluation seeds."""
    from ray import tune

    from agents.campaign import torch_threads

    torch_threads()
    score = sample_score(config["setup"], config["sample"], Path(tune.get_context().get_trial_dir()))
    return {"score": score}


def sample_score(setup: dict[str, Any], sample: dict[str, Any], folder: Path) -> float:
    import train
    from agents.campaign import env_score
    from agents.sb3 import load_hyperparams
    from agents.scoreboard import baseline_spec, run_scoreboard
    from evaluate import agent_spec

    env_id, algo = setup["env"], setup["algo"]
    entry = entry_with(load_hyperparams(algo, env_id, setup["conf_file"]), sample)
    conf = folder / "hyperparams.yml"
    conf.write_text(yaml.safe_dump({env_id: entry}, sort_keys=False))
    argv = ["--algo", algo, "--env", env_id, "-c", str(conf), "-n", str(setup["timesteps"]), "-f", str(folder)]
    argv += ["--seed", str(setup["seed"]), "--score-episodes", "0", "--eval-freq", "0", "--no-progress"]
    if setup["time_budget"]:
        argv += ["--time-budget", str(setup["time_budget"])]
    if train.main(argv) != 0:
        return float("-inf")
    run_dir = next((folder / algo).iterdir())
    score = env_score(env_id)
    specs = [agent_spec(env_id, algo, str(run_dir), "cpu", {})]
    if score.reference:
        specs.insert(0, baseline_spec(env_id, score.reference))
    board = run_scoreboard(env_id, specs, setup["eval_episodes"], train.EVAL_SEED, {}, record=False)
    reference = board.scores[0].result.metrics if score.reference else None
    values = score(board.scores[-1].result.metrics, reference)
    return float(np.mean(values)) if np.isfinite(values).all() else float("-inf")


def search(args: argparse.Namespace, base: dict[str, Any], out: Path) -> dict[str, Any]:
    """Run the search over the env's entry `base` (what load_hyperparams gives for args); write and return the
    best entry as {env_id: hyperparameters}."""
    from ray import tune
    from ray.tune.search.optuna import OptunaSearch

    from agents.campaign import init_ray
    from agents.sb3 import atomic_write
    from train import EVAL_SEED

    init_ray(args.address)
    setup = {
        "env": args.env,
        "algo": args.algo,
        "timesteps": args.timesteps,
        "time_budget": args.time_budget,
        "eval_episodes": args.eval_episodes,
        "seed": args.seed,
        # Absolute: the trials run in their own folders.
        "conf_file": str(Path(args.conf_file).resolve()) if args.conf_file else None,
    }
    started = time.time()
    tuner = tune.Tuner(
        search_trainable,
        param_space={"setup": setup, "sample": space(args.algo, base.get("gamma"))},
        tune_config=tune.TuneConfig(
            metric="score",
            mode="max",
            num_samples=args.trials,
            search_alg=OptunaSearch(sampler=sampler(args.seed, args.startup_trials)),
        ),
        run_config=tune.RunConfig(
            name=f"tune-{args.algo}-{args.env.replace('/', '_')}",
            storage_path=str((out.parent / "ray").resolve()),
            verbose=1 if args.progress else 0,
        ),
    )
    results = tuner.fit()
    best = results.get_best_result()
    entry = entry_with(base, best.config["sample"])
    entry["n_timesteps"] = float(args.timesteps)
    samples = ranked_scores(r.metrics.get("score", float("nan")) for r in results if r.metrics)
    header = (
        f"# {search_command(args)}"
        f"\n# best mean score {best.metrics['score']:.4f} on {args.eval_episodes} evaluation episodes (seed "
        f"{EVAL_SEED}…); all samples: {', '.join(f'{s:.3f}' for s in samples)}; {time.time() - started:.0f} s\n"
    )
    block = {args.env: entry}
    atomic_write(out, lambda p: Path(p).write_text(header + yaml.safe_dump(block, sort_keys=False)))
    return block


def search_command(args: argparse.Namespace) -> str:
    """The `leaderboard.py tune` command that reproduces the search (every flag that shapes its samples)."""
    command = f"leaderboard.py tune --env {args.env} --algo {args.algo}"
    if args.conf_file:
        command += f" -c {args.conf_file}"
    command += f" --trials {args.trials} --timesteps {args.timesteps}"
    if args.time_budget:
        command += f" --time-budget {args.time_budget:g}"
    command += f" --eval-episodes {args.eval_episodes} --seed {args.seed}"
    # Optuna's default is left out, so the records of searches made before the flag read as they were run.
    return command + (f" --startup-trials {args.startup_trials}" if args.startup_trials != STARTUP_TRIALS else "")


def ranked_scores(scores: Iterable[float]) -> list[float]:
    """The samples' scores best first; a failed sample (−inf, NaN) last."""
    values = [float(s) for s in scores]
    return sorted(values, key=lambda s: -s if np.isfinite(s) else np.inf)
