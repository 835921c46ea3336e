"""How precisely MinimumTime-v0's switch from traction to braking must fall (docs/results.md, the eleventh round).

A latched bang-bang rule on what an agent observes: in the slip-ratio action with `slip_target_max` = λp0 (a = +1
full traction, −1 full braking, tracked by the env's SRC), it brakes from the first decision at which the margin
V_lim(X) − V of the measured speed to the prior map's braking-limit curve (`braking_limit_feature`) falls below a
fixed threshold, and never accelerates again. Scored on a set's episodes (the env's limit ratio, 0 for a failed
maneuver, as the leaderboard does) per threshold, at a control rate (the SRC runs at it too) and with the decision
held for `--hold` control steps (decisions at policy_frequency / hold with the loop at policy_frequency).

    python -m tools.switch_window --policy-frequency 100 --thresholds 0.15 0.3 0.45
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.evaluation import rollout
from agents.scoreboard import make_eval_env

ENV_ID = "chassis/MinimumTime-v0"


class ThresholdSwitch:
    """Full traction until the braking-limit margin falls below `threshold` at a decision, then full braking."""

    name = "threshold_switch"

    def __init__(self, env: Any, threshold: float, hold: int = 1):
        self.layout = env.observation_layout
        self.n_axles = env.single_action_space.shape[0]
        self.threshold = threshold
        self.hold = hold
        self.reset(env.num_envs)

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.braking = np.zeros(num_envs, dtype=bool)
        self.steps = np.zeros(num_envs, dtype=np.int64)

    def episode_done(self, done: np.ndarray) -> None:
        self.braking[done] = False
        self.steps[done] = 0

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        measured = self.layout.decode(obs)
        margin = measured["prior_braking_limit"][:, 0] - measured["speed"]
        deciding = self.steps % self.hold == 0
        self.braking |= deciding & (margin < self.threshold)
        self.steps += 1
        return np.repeat(np.where(self.braking, -1.0, 1.0)[:, None], self.n_axles, axis=1)


def switch_window(
    thresholds: list[float], policy_frequency: int, hold: int, episodes: int, seed: int, env_kwargs: dict[str, Any]
) -> list[tuple[float, float, float]]:
    """(threshold, success rate, mean limit ratio) per threshold, on the same episodes."""
    rule = {"braking_limit_feature": True, "action_mode": "slip_target", "policy_frequency": policy_frequency}
    taken = sorted(set(env_kwargs) & {*rule, "slip_target_max"})
    if taken:
        raise ValueError(f"{', '.join(taken)}: set by the rule (the slip ratio at ±λp0, the braking-limit feature)")
    probe = make_eval_env(ENV_ID, 1, env_kwargs)  # the tires' λp0 as the env resolves it from the keywords
    lambda_p0 = probe.task.lambda_p0
    probe.close()
    venv = make_eval_env(ENV_ID, episodes, {**env_kwargs, **rule, "slip_target_max": lambda_p0})
    rows = []
    for threshold in thresholds:
        result = rollout(venv, ThresholdSwitch(venv, threshold, hold), seed)
        success, ratio = result.metrics["success"], result.metrics["limit_ratio"]
        rows.append((threshold, float(np.mean(success)), float(np.mean(ratio))))
    venv.close()
    return rows


def main(argv: list[str] | None = None) -> int:
    from agents.cli import OneLineParser, add_env_kwargs_flag, seed_type

    parser = OneLineParser(prog="python -m tools.switch_window", description=__doc__.split("\n\n")[0])
    parser.add_argument("--thresholds", type=float, nargs="+", default=[0.0, 0.15, 0.3], help="margins [m/s]")
    parser.add_argument("--policy-frequency", type=int, default=100, help="control rate [Hz] (default: %(default)s)")
    parser.add_argument("--hold", type=int, default=1, help="control steps a decision is held (default: %(default)s)")
    parser.add_argument("--episodes", type=int, default=64, help="episodes (default: %(default)s)")
    parser.add_argument("--seed", type=seed_type, default=1000, help="seed of episode 0 (default: %(default)s)")
    parser.add_argument("--scenario", default=None, help="env scenario (shorthand for --env-kwargs scenario:'NAME')")
    add_env_kwargs_flag(parser)
    args = parser.parse_args(argv)
    if args.episodes < 1 or args.hold < 1:
        parser.error("--episodes and --hold must be at least 1")
    env_kwargs = {**args.env_kwargs, **({"scenario": args.scenario} if args.scenario else {})}
    try:
        rows = switch_window(args.thresholds, args.policy_frequency, args.hold, args.episodes, args.seed, env_kwargs)
    except (ValueError, TypeError) as err:
        parser.exit(2, f"{parser.prog}: error: {err}\n")
    rate = args.policy_frequency / args.hold
    where = f"{ENV_ID}, {env_kwargs or 'default'}, {args.episodes} episodes from seed {args.seed}"
    print(f"{where}; decisions at {rate:g} Hz, the SRC at {args.policy_frequency} Hz:\n")
    print("| threshold [m/s] | success | limit ratio |\n|---|---|---|")
    for threshold, success, ratio in rows:
        print(f"| {threshold:g} | {success:.3f} | {ratio:.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
