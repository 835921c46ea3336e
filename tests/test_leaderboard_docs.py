"""docs/leaderboard.md gives one `train.py` command per learned agent of the standard suite: each trains what
the campaign trains (algorithm, env, timesteps, budget, evaluation period, residual, config block and env
keywords), apart from what only the campaign sets (its log folder, checkpoints, no scoring, no progress bar)."""

from __future__ import annotations

import shlex
from pathlib import Path

import pytest

import train
from agents.campaign import train_argv, trials_of
from agents.sb3 import load_hyperparams
from agents.suite import load_suite

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "leaderboard.md"
SUITE = ROOT / "configs" / "leaderboard.yml"
#: What a training run is: the options that change the agent.
AGENT_OPTIONS = ("algo", "env", "n_timesteps", "time_budget", "eval_freq", "residual", "residual_scale")


def reproduce_table(text: str) -> dict[tuple[str, str], list[str]]:
    """(env id, agent) → the command's arguments after `python train.py`, from the table under
    "Reproducing an agent"; a row "the same with `FLAGS`" is the row above with FLAGS set."""
    table = text.split("### Reproducing an agent", 1)[1].split("\n\n| env | agent | command |", 1)[1]
    commands: dict[tuple[str, str], list[str]] = {}
    previous: list[str] = []
    for line in table.strip("\n").split("\n\n", 1)[0].splitlines()[1:]:  # after the |---| line
        env, agent, command = (cell.strip().strip("`") for cell in line.strip().strip("|").split("|"))
        if command.startswith("the same with"):
            args = with_flags(previous, shlex.split(command.removeprefix("the same with").strip().strip("`")))
        else:
            tokens = shlex.split(command)
            assert tokens[:2] == ["python", "train.py"], f"{env} {agent}: not a train.py command: {command}"
            args = tokens[2:]
        commands[(f"chassis/{env}", agent)] = previous = args
    return commands


def with_flags(args: list[str], flags: list[str]) -> list[str]:
    """`args` with each (flag, value) pair of `flags` replacing that flag's value, or appended."""
    args = list(args)
    for flag, value in zip(flags[::2], flags[1::2]):
        if flag in args:
            args[args.index(flag) + 1] = value
        else:
            args += [flag, value]
    return args


def agent_of(args: list[str], seed: int) -> dict:
    """What the arguments train: the agent options, the config block and the env keywords it runs with."""
    ns = train.build_parser().parse_args([str(seed) if token == "S" else token for token in args])
    options = {key: getattr(ns, key) for key in AGENT_OPTIONS}
    block = load_hyperparams(ns.algo, ns.env, ns.conf_file, residual=ns.residual is not None)
    env_kwargs = {**block.get("env_kwargs", {}), **ns.env_kwargs}
    return {**options, "seed": ns.seed, "block": {k: v for k, v in block.items() if k != "env_kwargs"}, **env_kwargs}


def test_the_docs_give_the_campaigns_train_command_for_every_agent(tmp_path):
    commands = reproduce_table(DOC.read_text())
    trials = trials_of(load_suite(SUITE))
    assert {(t.env_id, t.controller) for t in trials} == set(commands), "agents without a command, or stale rows"
    for trial in trials:
        documented = agent_of(commands[(trial.env_id, trial.controller)], trial.seed)
        assert documented == agent_of(train_argv(trial, tmp_path), trial.seed), f"{trial.name}: the docs differ"


@pytest.mark.parametrize(
    "change", [("--time-budget", "121"), ("-n", "999"), ("--algo", "sac"), ("--env-kwargs", "sensing_features:True")]
)
def test_a_documented_command_that_trains_another_agent_is_caught(change, tmp_path):
    trial = next(t for t in trials_of(load_suite(SUITE)) if t.env_id == "chassis/PreviewSuspension-v0")
    args = train_argv(trial, tmp_path)
    assert agent_of(with_flags(args, list(change)), trial.seed) != agent_of(args, trial.seed)
