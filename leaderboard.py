"""Leaderboard campaigns: train every (env, algo, seed) of a suite, score the agents and the baselines on
held-out test sets, and report normalized scores with bootstrap intervals (docs/leaderboard.md).

    python leaderboard.py run --suite configs/leaderboard.yml [--out DIR] [--address ADDR]
                              [--cpus-per-trial 1] [--max-concurrent N] [--only ENV_ID ...]
    python leaderboard.py report --out DIR
    python leaderboard.py tune --env ID --algo ppo [-c FILE] --trials N [--address ADDR] [--out FILE]

Without --address Ray starts inside this process (no dashboard, a small object store, at most the
machine's cores); with --address it joins a running cluster (`ray start --head` on one machine,
`ray start --address HEAD:6379` on the others, chassis-gym installed on each). Rerunning `run` on the
same --out skips finished trials, resumes interrupted ones from their checkpoints and re-scores only
what changed; a failed trial is recorded with its error and the campaign goes on. A user error
prints one line and exits with status 2 before any trial starts.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path
from typing import Any

import yaml

from agents.cli import (
    ALGORITHM_NAMES,
    EXIT_INTERRUPTED,
    CliError,
    OneLineParser,
    add_progress_flags,
    check_output_folder,
    report,
    want_progress,
)
from agents.search import STARTUP_TRIALS


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="leaderboard.py", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    commands = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    run = commands.add_parser("run", help="train, score and report a suite")
    run.add_argument("--suite", required=True, help="suite YAML (configs/leaderboard.yml)")
    run.add_argument("--out", default=None, help="campaign folder (default: results/<suite name>)")
    add_ray_flags(run)
    run.add_argument("--cpus-per-trial", type=float, default=1.0, help="CPUs per training trial (default: 1)")
    run.add_argument(
        "--max-concurrent", type=int, default=0, help="trials at a time; 0: as many as the CPUs allow (default)"
    )
    run.add_argument("--only", nargs="+", metavar="ENV_ID", default=None, help="run only these envs of the suite")
    add_progress_flags(run, "Ray Tune's trial table and of the scoring")
    rep = commands.add_parser("report", help="write the report of a campaign folder again")
    rep.add_argument("--out", required=True, help="campaign folder")
    rep.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    tune = commands.add_parser("tune", help="search hyperparameters with Ray Tune's Optuna search")
    tune.add_argument("--env", required=True, help="environment id")
    tune.add_argument("--algo", choices=ALGORITHM_NAMES, default="ppo", help="algorithm (default: %(default)s)")
    tune.add_argument(
        "-c",
        "--conf-file",
        default=None,
        help="hyperparameter YAML whose entry for the env the samples override, its env_kwargs kept "
        "(default: configs/<algo>.yml)",
    )
    tune.add_argument("--trials", type=int, required=True, help="hyperparameter samples")
    tune.add_argument("--timesteps", type=int, default=200_000, help="timesteps per sample (default: %(default)s)")
    tune.add_argument("--time-budget", type=float, default=None, metavar="SECONDS", help="per sample, optional")
    tune.add_argument("--eval-episodes", type=int, default=32, help="objective's episodes (default: %(default)s)")
    tune.add_argument(
        "--seed", type=int, default=0, help="seed of every sample's agent and of the sampler (default: %(default)s)"
    )
    tune.add_argument(
        "--startup-trials",
        type=int,
        default=STARTUP_TRIALS,
        metavar="K",
        help=f"samples drawn at random before TPE models the scores (default: Optuna's {STARTUP_TRIALS}; a search "
        "of at most K samples is a seeded random search, the same points for every env of the algorithm)",
    )
    tune.add_argument("--out", default=None, help="YAML block written here (default: results/tune/<algo>_<env>.yml)")
    add_ray_flags(tune)
    add_progress_flags(tune, "Ray Tune's trial table")
    return parser


def add_ray_flags(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--address", default=None, help="Ray cluster to join (default: start Ray in this process)")


def default_out(suite_name: str) -> Path:
    return Path("results") / suite_name


def run(args: argparse.Namespace) -> int:
    from agents.campaign import init_ray, is_finished, is_scored, run_scorings, run_trials, scorings_of, trials_of
    from agents.report import write_report
    from agents.suite import SuiteError, load_suite

    try:
        suite = load_suite(args.suite).only(args.only)
    except SuiteError as err:
        raise CliError(str(err)) from None
    if not args.cpus_per_trial > 0 or args.max_concurrent < 0:
        raise CliError("--cpus-per-trial must be > 0 and --max-concurrent >= 0")
    # Absolute: Ray Tune runs each trial in its own working directory.
    out = (Path(args.out) if args.out else default_out(suite.name)).resolve()
    check_output_folder(out, "--out")
    out.mkdir(parents=True, exist_ok=True)
    save_suite(args.suite, out)
    progress = want_progress(args.progress)
    trials = trials_of(suite)
    todo = [trial for trial in trials if not is_finished(trial, out)]
    print(f"suite {suite.name!r}: {len(trials)} trials, {len(trials) - len(todo)} finished before → {out}")
    init_ray(args.address)
    run_trials(todo, out, args.cpus_per_trial, args.max_concurrent, verbose=1 if progress else 0)
    items = scorings_of(suite, out)
    missing = [item for item in items if not is_scored(item, out)]
    print(f"scoring: {len(items)} controller × test set entries, {len(items) - len(missing)} up to date")
    errors = run_scorings(missing, out, progress)
    for error in errors:
        print(f"scoring failed: {error}", file=sys.stderr)
    written = write_report(suite, out)
    print(f"report: {', '.join(str(p) for p in written[:3])} (+{len(written) - 3} plots)")
    return 0


def save_suite(source: str, out: Path) -> None:
    """The suite file beside the results, so `report` needs only --out."""
    from agents.sb3 import atomic_write

    target = out / "suite.yml"
    if Path(source).resolve() != target.resolve():
        atomic_write(target, lambda p: shutil.copyfile(source, p))


def report_command(args: argparse.Namespace) -> int:
    from agents.report import write_report
    from agents.suite import SuiteError, load_suite

    out = Path(args.out)
    if not (out / "suite.yml").is_file():
        raise CliError(f"--out {out}: no suite.yml there (not a leaderboard.py campaign folder)")
    try:
        suite = load_suite(out / "suite.yml")
    except SuiteError as err:
        raise CliError(str(err)) from None
    for path in write_report(suite, out, plots=not args.no_plots):
        print(path)
    return 0


def tune_command(args: argparse.Namespace) -> int:
    from agents.cli import check_env_kwargs
    from agents.sb3 import ConfigError, check_hidden_observations, load_hyperparams
    from agents.search import search

    check_env_kwargs(args.env, {})
    try:  # every sample trains from this entry: a missing or unusable one is refused before Ray starts
        entry = load_hyperparams(args.algo, args.env, args.conf_file)
        check_env_kwargs(args.env, entry.get("env_kwargs") or {})
        check_hidden_observations(args.env, entry)
    except ConfigError as err:
        raise CliError(str(err)) from None
    if args.trials < 1 or args.timesteps < 1 or args.eval_episodes < 1 or args.startup_trials < 1:
        raise CliError("--trials, --timesteps, --eval-episodes and --startup-trials must be >= 1")
    out = Path(args.out) if args.out else Path("results") / "tune" / f"{args.algo}_{args.env.replace('/', '_')}.yml"
    check_output_folder(out.parent, "--out")
    best = search(args, entry, out)
    print(yaml.safe_dump(best, sort_keys=False))
    return 0


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    commands: dict[str, Any] = {"run": run, "report": report_command, "tune": tune_command}
    try:
        return commands[args.command](args)
    except CliError as err:
        return report("leaderboard.py", err)
    except KeyboardInterrupt:
        return report("leaderboard.py", "interrupted; rerun the same command to resume", EXIT_INTERRUPTED)


if __name__ == "__main__":
    sys.exit(main())
