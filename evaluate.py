"""Score controllers on the same seeded episodes: baselines, trained agents, physical limit.

    python evaluate.py --env chassis/Traction-v0 --controllers src,full_throttle \\
        --agent ppo=logs/ppo/chassis_Traction-v0_1 --episodes 64 --seed 1000 --out results/traction

Writes OUT/scoreboard.csv (one row per episode: env_id, scenario, controller, episode, seed,
then the env's metrics), OUT/scoreboard.md (mean ± std per controller and the physical
limit) and PNG plots. Every input (output folder included) is checked before anything runs;
on an error one line is printed on stderr, the exit status is 2 and nothing is written. Ctrl-C
or SIGTERM exits with status 130 and leaves OUT as it was (the files are staged, then renamed
together).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

import envs  # noqa: F401  (registers the environments)
from agents.cli import (
    EXIT_INTERRUPTED,
    CliError,
    OneLineParser,
    add_env_kwargs_flag,
    add_progress_flags,
    check_device,
    check_env_kwargs,
    check_output_folder,
    check_seed_range,
    load_run_config,
    report,
    seed_type,
    sigterm_as_interrupt,
    want_progress,
)
from agents.scoreboard import (
    ControllerSpec,
    EnvConfigError,
    WrittenThenInterrupted,
    baseline_spec,
    markdown,
    run_scoreboard,
    write_scoreboard,
)
from baselines import baseline_names

DEFAULT_ENV = "chassis/Traction-v0"


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="evaluate.py", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--env", default=DEFAULT_ENV, help="environment id (default: %(default)s)")
    parser.add_argument(
        "--controllers",
        default="all",
        help="comma-separated baseline names, 'all' (default: the env's listed baselines) or 'none'",
    )
    parser.add_argument(
        "--agent",
        action="append",
        default=[],
        metavar="NAME=PATH",
        help="a trained agent: run folder or model .zip (repeatable)",
    )
    parser.add_argument("--episodes", type=int, default=32, help="episodes per controller (default: %(default)s)")
    parser.add_argument(
        "--seed", type=seed_type, default=1000, help="seed of episode 0; episode k uses seed+k (default: %(default)s)"
    )
    parser.add_argument("--scenario", default=None, help="env scenario (shorthand for --env-kwargs scenario:'NAME')")
    add_env_kwargs_flag(parser)
    parser.add_argument("--out", default="results", help="output folder (default: %(default)s)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.add_argument("--device", default="cpu", help="torch device for agents (default: %(default)s)")
    add_progress_flags(parser, "episodes")
    return parser


def controller_factories(
    env_id: str, names: str, agents: list[str], device: str, env_kwargs: dict[str, Any] | None = None
) -> list[ControllerSpec]:
    """Resolve --controllers and --agent into scoreboard entries; CliError on anything unknown or missing."""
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
        factories.append(agent_spec(env_id, label, path, device, env_kwargs or {}))
    names_seen = [spec.name for spec in factories]
    if len(set(names_seen)) != len(names_seen):
        raise CliError(f"controller names must be unique, got {names_seen}")
    if not factories:
        raise CliError("nothing to evaluate: give --controllers or --agent")
    return factories


def agent_run_config(label: str, path: str) -> dict[str, Any]:
    """The config.yml train.py wrote beside the agent's model ({} for a model on its own)."""
    from agents.residual import run_config_path

    config = run_config_path(path)
    if not config.is_file():
        return {}
    run = load_run_config(config, f"agent {label!r}")
    if not isinstance(run.get("env_kwargs") or {}, dict):
        raise CliError(f"agent {label!r}: env_kwargs in {config} must be a mapping")
    return run


def agent_residual(label: str, run: dict[str, Any], env_id: str) -> Any:
    """The residual spec a run recorded (None for a plain agent), checked against `env_id`."""
    from agents.residual import residual_spec_of

    spec = residual_spec_of(run.get("residual"), f"agent {label!r}")
    if spec is not None:
        try:
            spec.check(env_id)
        except ValueError as err:
            raise CliError(f"agent {label!r}: {err}") from None
    return spec


def agent_spec(env_id: str, label: str, path: str, device: str, env_kwargs: dict[str, Any]) -> ControllerSpec:
    """A trained agent's scoreboard entry, on an env built with the observation keywords it
    was trained with; CliError if it cannot be loaded or does not fit that env."""
    from agents.residual import ResidualController
    from agents.sb3 import load_agent
    from baselines import make_baseline
    from envs import observation_overrides

    try:
        agent = load_agent(label, path, device=device)
    except (FileNotFoundError, ValueError) as err:
        raise CliError(f"agent {label!r}: {err}") from None
    run = agent_run_config(label, path)
    residual = agent_residual(label, run, env_id)
    trained_with = run.get("env_kwargs") or {}
    try:  # the trained env's resolved values (its scenario's included) where the scoring env's differ
        trained = observation_overrides(env_id, trained_with)
    except (ValueError, TypeError) as err:
        raise CliError(f"agent {label!r}: its run's env_kwargs are invalid for {env_id}: {err}") from None
    scoring = observation_overrides(env_id, env_kwargs)
    overrides = {key: value for key, value in trained.items() if scoring.get(key) != value}
    n_stack = stacked_frames(label, run)
    check_agent_fits(label, agent.model, env_id, {**env_kwargs, **overrides}, residual is not None, n_stack)
    if residual is None:
        return ControllerSpec(label, lambda venv, a=agent: a, overrides)

    def residual_controller(venv: Any, a: Any = agent, r: Any = residual) -> Any:
        # a residual agent scores together with the baseline it corrects
        return ResidualController(label, a, make_baseline(env_id, r.baseline, venv), r.scale)

    return ControllerSpec(label, residual_controller, overrides)


def stacked_frames(label: str, run: dict[str, Any]) -> int:
    """The frames the agent's run stacked (its config.yml's `frame_stack`; 1 for a model without one)."""
    from agents.sb3 import ConfigError, frame_stack

    hyperparams = run.get("hyperparams")
    try:
        return frame_stack(hyperparams if isinstance(hyperparams, dict) else {})
    except ConfigError as err:
        raise CliError(f"agent {label!r}: its run's {err}") from None


def check_agent_fits(
    label: str, model: Any, env_id: str, env_kwargs: dict[str, Any], residual: bool, n_stack: int
) -> None:
    """The agent observes (`n_stack` frames of the observation) and acts in the shapes of the env it will be
    scored on (an agent trained on another env, or with other observation keywords, would fail mid-run)."""
    try:
        observation, action = check_env_kwargs(env_id, env_kwargs)
    except CliError as err:
        raise CliError(f"agent {label!r}: {err}") from None
    width = observation.shape[0] + action.shape[0] if residual else observation.shape[0]
    wanted = (width * n_stack,)
    got = (model.observation_space.shape, model.action_space.shape)
    if got != (wanted, action.shape):
        raise CliError(
            f"agent {label!r} has observation shape {got[0]} and action shape {got[1]}, but {env_id} with "
            f"{env_kwargs or 'its defaults'} gives {wanted} and {action.shape}: trained on another env or keywords?"
        )


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    env_kwargs = dict(args.env_kwargs)
    if args.scenario is not None:
        env_kwargs["scenario"] = args.scenario
    stage = "before scoring"
    try:
        with sigterm_as_interrupt():  # SIGTERM as Ctrl-C: the staged files are removed
            check_arguments(args, env_kwargs)
            factories = controller_factories(args.env, args.controllers, args.agent, args.device, env_kwargs)
            stage = "while scoring"
            board = score(args, factories, env_kwargs)
            stage = f"while writing {args.out}"
            write_scoreboard(board, args.out, plots=not args.no_plots)
    except CliError as err:
        return report("evaluate.py", err)
    except WrittenThenInterrupted:
        return report("evaluate.py", f"interrupted after writing {args.out}", EXIT_INTERRUPTED)
    except KeyboardInterrupt:
        return report("evaluate.py", f"interrupted {stage}; {args.out} left as it was", EXIT_INTERRUPTED)
    print(markdown(board))
    print(f"wrote {args.out}/scoreboard.csv, scoreboard.md{'' if args.no_plots else ' and plots'}")
    return 0


def check_arguments(args: argparse.Namespace, env_kwargs: dict[str, Any]) -> None:
    """Everything that can be checked before loading agents or running episodes."""
    if args.episodes < 1:
        raise CliError(f"--episodes must be >= 1, got {args.episodes}")
    check_seed_range("--seed", args.seed, args.episodes)
    check_device(args.device)
    check_output_folder(args.out, "--out", staged_beside=True)
    check_env_kwargs(args.env, env_kwargs)


def score(args: argparse.Namespace, factories: list[ControllerSpec], env_kwargs: dict[str, Any]) -> Any:
    try:
        progress = want_progress(args.progress)
        return run_scoreboard(
            args.env, factories, args.episodes, args.seed, env_kwargs, record=not args.no_plots, progress=progress
        )
    except EnvConfigError as err:
        raise CliError(str(err)) from None


if __name__ == "__main__":
    sys.exit(main())
