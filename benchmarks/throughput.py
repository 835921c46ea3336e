"""Throughput of a chassis-gym env: single env, native vector env, SyncVectorEnv, PPO.

    python benchmarks/throughput.py [--env chassis/Traction-v0] [--seconds 3] [--ppo-steps 100000]

Prints one table measured in one run, with the ratios the targets refer to (issue #2, for
Traction-v0): native N = 4096 ≥ 1,000,000 env-steps/s and ≥ 50× SyncVectorEnv per env-step;
single env ≥ 10,000 steps/s. For MinimumTime-v0 the largest batch is N = 1024 and the table
adds the cost of generating an episode (estimation run and oracle, batched over a pool).
Timings are wall-clock on whatever machine runs this; compare ratios.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import envs  # noqa: E402,F401

ENV_ID = "chassis/Traction-v0"
#: Native batch sizes measured per env (MinimumTime's first reset generates N × pool episodes).
SIZES = {"chassis/Traction-v0": (1, 64, 1024, 4096), "chassis/MinimumTime-v0": (1, 64, 1024)}


def time_single(env_id: str, seconds: float) -> float:
    env = gym.make(env_id)
    env.reset(seed=0)
    action = np.ones(env.action_space.shape, dtype=np.float32)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        _, _, terminated, truncated, _ = env.step(action)
        steps += 1
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def time_vector(env_id: str, num_envs: int, seconds: float, mode: str = "vector_entry_point") -> float:
    vec = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode=mode)
    vec.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (num_envs,) + vec.single_action_space.shape)
    vec.step(actions)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        vec.step(actions)
        steps += 1
    rate = steps * num_envs / (time.perf_counter() - start)
    vec.close()
    return rate


def time_ppo(env_id: str, timesteps: int) -> float:
    from stable_baselines3 import PPO

    from agents.sb3 import load_hyperparams, make_vec_env

    params = load_hyperparams("ppo", env_id)
    venv = make_vec_env(env_id, int(params["n_envs"]), seed=0, env_kwargs={})
    model = PPO("MlpPolicy", venv, n_steps=params["n_steps"], batch_size=params["batch_size"], n_epochs=params["n_epochs"], device="cpu", seed=0)
    model.learn(params["n_steps"] * int(params["n_envs"]))  # warm-up: one update
    start = time.perf_counter()
    model.learn(timesteps, reset_num_timesteps=False)
    return timesteps / (time.perf_counter() - start)


def time_episode_generation(env_id: str, num_envs: int = 64) -> float:
    """Seconds per generated episode of MinimumTime-v0 (estimation run + oracle, one pool)."""
    vec = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
    start = time.perf_counter()
    vec.reset(seed=0)
    episodes = num_envs * vec.unwrapped.task.pool_size
    return (time.perf_counter() - start) / episodes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default=ENV_ID, choices=sorted(SIZES), help="environment (default: %(default)s)")
    parser.add_argument("--seconds", type=float, default=3.0, help="measuring time per row (default: %(default)s)")
    parser.add_argument("--ppo-steps", type=int, default=100_000, help="PPO timesteps to time, 0 skips (default: %(default)s)")
    args = parser.parse_args()
    env_id = args.env
    sizes = SIZES[env_id]
    print(f"{env_id} — machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, numpy {np.__version__}, python {platform.python_version()}")
    rows = [("single env (gym.make)", time_single(env_id, args.seconds))]
    native = {n: time_vector(env_id, n, args.seconds) for n in sizes}
    rows += [(f"native vector env N={n}", rate) for n, rate in native.items()]
    sync = time_vector(env_id, 8, args.seconds, "sync")
    rows.append(("SyncVectorEnv N=8", sync))
    if args.ppo_steps > 0:
        rows.append(("PPO training (adapter, config n_envs)", time_ppo(env_id, args.ppo_steps)))
    print(f"\n| {'what':40s} | {'steps/s':>12s} |\n|{'-' * 42}|{'-' * 14}|")
    for name, rate in rows:
        print(f"| {name:40s} | {rate:12,.0f} |")
    single, top = rows[0][1], sizes[-1]
    print("\n| ratio | value | target |\n|---|---|---|")
    print(f"| native N={top} / SyncVectorEnv N=8 (per env-step) | {native[top] / sync:,.0f}× | ≥ 50× |")
    print(f"| native N={top} / single env | {native[top] / single:,.0f}× | – |")
    print(f"| native N={top} absolute | {native[top]:,.0f} env-steps/s | ≥ 1,000,000 (floor 300,000) at N=4096 |")
    print(f"| single env absolute | {single:,.0f} steps/s | ≥ 10,000 (floor 5,000) |")
    if env_id == "chassis/MinimumTime-v0":
        print(f"| episode generation (estimation run + oracle), N=64 pool | {1e3 * time_episode_generation(env_id):.1f} ms per episode | – |")


if __name__ == "__main__":
    main()
