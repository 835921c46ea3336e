"""Score controllers on the same seeded episodes: baselines, trained agents, physical limit.

    python evaluate.py --env chassis/Traction-v0 --controllers src,full_throttle \\
        --agent ppo=logs/ppo/chassis_Traction-v0_1 --episodes 64 --seed 1000 --out results/traction

Writes OUT/scoreboard.csv (one row per episode: env_id, scenario, controller, episode, seed,
then the env's metrics), OUT/scoreboard.md (mean ± std per controller and the physical
limit) and PNG plots. Every input is checked before anything runs; on an error one line is
printed, the exit status is non-zero and nothing is written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


import envs  # noqa: F401  (registers the environments)
from agents.cli import CliError, StoreDict, check_env_kwargs
from agents.scoreboard import ControllerSpec, baseline_spec, markdown, run_scoreboard, write_scoreboard
from baselines import baseline_names

DEFAULT_ENV = "chassis/Traction-v0"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default=DEFAULT_ENV, help="environment id (default: %(default)s)")
    parser.add_argument(
        "--controllers", default="all", help="comma-separated baseline names, 'all' (default: the env's listed baselines) or 'none'"
    )
    parser.add_argument("--agent", action="append", default=[], metavar="NAME=PATH", help="a trained agent: run folder or model .zip (repeatable)")
    parser.add_argument("--episodes", type=int, default=32, help="episodes per controller (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=1000, help="seed of episode 0; episode k uses seed+k (default: %(default)s)")
    parser.add_argument("--scenario", default=None, help="env scenario (shorthand for --env-kwargs scenario:'NAME')")
    parser.add_argument("--env-kwargs", nargs="+", action=StoreDict, default={}, metavar="KEY:VALUE", help="env keywords as Python literals, e.g. surface:'snow'")
    parser.add_argument("--out", default="results", help="output folder (default: %(default)s)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.add_argument("--device", default="cpu", help="torch device for agents (default: %(default)s)")
    return parser


def controller_factories(env_id: str, names: str, agents: list[str], device: str) -> list[ControllerSpec]:
    """Resolve --controllers and --agent into scoreboard entries; CliError on anything unknown or missing."""
    from agents.residual import ResidualController, residual_of_run, run_config
    from agents.sb3 import load_agent
    from baselines import make_baseline
    from envs import observation_keywords

    available = baseline_names(env_id)
    if names == "all":
        chosen = baseline_names(env_id, listed_only=True)
    elif names == "none":
        chosen = []
    else:
        chosen = [n.strip() for n in names.split(",") if n.strip()]
    factories: list[ControllerSpec] = []
    for name in chosen:
        if name not in available:
            raise CliError(f"unknown controller {name!r} for {env_id}; available: {', '.join(available) or 'none'}")
        factories.append(baseline_spec(env_id, name))
    for spec in agents:
        label, sep, path = spec.partition("=")
        if not sep or not label or not path:
            raise CliError(f"--agent expects NAME=PATH, got {spec!r}")
        try:
            agent = load_agent(label, path, device=device)
            residual = residual_of_run(path)
            if residual is not None:
                residual.check(env_id)
        except (FileNotFoundError, ValueError) as err:
            raise CliError(f"agent {label!r}: {err}") from None
        trained_with = run_config(path).get("env_kwargs") or {}
        overrides = {key: trained_with[key] for key in observation_keywords(env_id) if key in trained_with}
        if residual is None:
            factories.append(ControllerSpec(label, lambda venv, a=agent: a, overrides))
        else:  # a residual agent scores together with the baseline it corrects
            factories.append(
                ControllerSpec(label, lambda venv, a=agent, r=residual, n=label: ResidualController(n, a, make_baseline(env_id, r.baseline, venv), r.scale), overrides)
            )
    names_seen = [spec.name for spec in factories]
    if len(set(names_seen)) != len(names_seen):
        raise CliError(f"controller names must be unique, got {names_seen}")
    if not factories:
        raise CliError("nothing to evaluate: give --controllers or --agent")
    return factories


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    env_kwargs = dict(args.env_kwargs)
    if args.scenario is not None:
        env_kwargs["scenario"] = args.scenario
    try:
        if args.episodes < 1:
            raise CliError(f"--episodes must be >= 1, got {args.episodes}")
        if Path(args.out).exists() and not Path(args.out).is_dir():
            raise CliError(f"--out {args.out} exists and is not a folder")
        check_env_kwargs(args.env, env_kwargs)
        factories = controller_factories(args.env, args.controllers, args.agent, args.device)
        board = run_scoreboard(args.env, factories, args.episodes, args.seed, env_kwargs, record=not args.no_plots)
        write_scoreboard(board, args.out, plots=not args.no_plots)
    except CliError as err:
        print(f"evaluate.py: error: {err}", file=sys.stderr)
        return 2
    print(markdown(board))
    print(f"wrote {args.out}/scoreboard.csv, scoreboard.md{'' if args.no_plots else ' and plots'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
