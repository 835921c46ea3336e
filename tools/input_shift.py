"""How far a trained agent's inputs leave its training range on a test set (docs/leaderboard.md, "Inputs training
held constant").

Rolls the agent on a test set's episodes, as the scoreboard does, and measures every observation block through the
normalisation the agent was trained with: z = (o − mean) / std, VecNormalize's frozen statistics, before its ±10
clip. Per block: the share of steps with |z| > 3 (outside nearly all of training), the share at the clip (|z| ≥ 10),
the largest |z|, the least training std, and whether the agent is fed the block's training value there instead
(`agents.sb3.CONSTANT_INPUT_SPREAD`: an entry its training held constant, a block of its `hidden_observations` among
them).

    python -m tools.input_shift --agent results/standard/runs/chassis_Cornering-v0/ppo_slip_target_path/seed_0/ppo/\
chassis_Cornering-v0_1 --scenario test
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.sb3 import AgentController
from agents.scoreboard import make_eval_env


@dataclass(frozen=True)
class BlockShift:
    block: str
    beyond_3_std: float  # share of steps with |z| > 3 in some entry of the block
    at_clip: float  # share with |z| ≥ the clip (10)
    largest: float  # largest |z|
    training_std: float  # the block's least training std (scaled units)
    held: bool  # some entry is fed its training value (CONSTANT_INPUT_SPREAD)


def input_shift(agent: AgentController, venv: Any, seed: int) -> list[BlockShift]:
    """Roll `agent` on every episode of `venv` once (from `seed`) and measure each block's normalised inputs."""
    if agent.obs_rms is None:
        raise ValueError(f"agent {agent.name!r} was trained without observation normalisation: nothing to measure")
    obs, info = venv.reset(seed=seed)
    agent.reset(venv.num_envs)
    finished = np.zeros(venv.num_envs, dtype=bool)
    steps = []
    while not finished.all():
        steps.append(np.abs(agent.standardised(obs[~finished])))
        obs, _, terminated, truncated, info = venv.step(agent.act(obs, info))
        done = terminated | truncated
        agent.episode_done(done)
        finished |= done
    z = np.concatenate(steps)
    layout = venv.observation_layout
    shifts = []
    for block in layout.blocks:
        columns = layout.slice(block.name)
        part = z[:, columns]
        shifts.append(
            BlockShift(
                block.name,
                float(np.mean((part > 3.0).any(axis=1))),
                float(np.mean((part >= agent.clip_obs).any(axis=1))),
                float(part.max()),
                float(np.sqrt(agent.obs_rms.var[columns]).min()),
                bool(agent.constant_inputs[columns].any()),
            )
        )
    return shifts


def markdown(shifts: list[BlockShift]) -> str:
    lines = [
        "| block | steps beyond 3 std | steps at the clip | largest \\|z\\| | least training std | held |",
        "|---|---|---|---|---|---|",
    ]
    for s in shifts:
        lines.append(
            f"| `{s.block}` | {s.beyond_3_std:.3f} | {s.at_clip:.3f} | {s.largest:.1f} | {s.training_std:.2g} | "
            f"{'yes' if s.held else ''} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from agents.cli import CliError, OneLineParser, add_env_kwargs_flag, load_run_config, seed_type
    from evaluate import agent_spec

    parser = OneLineParser(prog="python -m tools.input_shift", description=__doc__.split("\n\n")[0])
    parser.add_argument("--agent", required=True, help="run folder train.py wrote (its config.yml names the env)")
    parser.add_argument("--episodes", type=int, default=32, help="episodes (default: %(default)s)")
    parser.add_argument("--seed", type=seed_type, default=2000, help="seed of episode 0 (default: %(default)s, test's)")
    parser.add_argument("--scenario", default=None, help="env scenario (shorthand for --env-kwargs scenario:'NAME')")
    add_env_kwargs_flag(parser)
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes {args.episodes} must be at least 1")
    env_kwargs = {**args.env_kwargs, **({"scenario": args.scenario} if args.scenario else {})}
    try:
        env_id = load_run_config(Path(args.agent) / "config.yml", f"agent {args.agent}").get("env")
        if not isinstance(env_id, str):
            raise CliError(f"{args.agent}/config.yml names no env")
        spec = agent_spec(env_id, "agent", args.agent, "cpu", env_kwargs)
        ran_with = {**env_kwargs, **spec.env_overrides}
        venv = make_eval_env(env_id, args.episodes, ran_with)
        agent = spec.factory(venv)
        if not isinstance(agent, AgentController):
            raise CliError(f"{args.agent} is a residual agent: its policy sees the baseline's action too; not measured")
        shifts = input_shift(agent, venv, args.seed)
    except (CliError, ValueError, TypeError) as err:
        parser.exit(2, f"{parser.prog}: error: {err}\n")
    print(f"{env_id}, {ran_with or 'default'}, {args.episodes} episodes from seed {args.seed}:\n")
    print(markdown(shifts))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
