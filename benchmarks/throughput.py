"""Throughput of chassis/Traction-v0: single env, native vector env, SyncVectorEnv, PPO.

    python benchmarks/throughput.py [--seconds 3] [--ppo-steps 100000]

Prints one table measured in one run, with the ratios the targets refer to (issue #2):
native N = 4096 ≥ 1,000,000 env-steps/s and ≥ 50× SyncVectorEnv per env-step; single env
≥ 10,000 steps/s. Timings are wall-clock on whatever machine runs this; compare ratios.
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


def time_single(seconds: float) -> float:
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    action = np.ones(2, dtype=np.float32)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        _, _, terminated, truncated, _ = env.step(action)
        steps += 1
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def time_vector(num_envs: int, seconds: float, mode: str = "vector_entry_point") -> float:
    vec = gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode=mode)
    vec.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (num_envs, 2))
    vec.step(actions)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        vec.step(actions)
        steps += 1
    rate = steps * num_envs / (time.perf_counter() - start)
    vec.close()
    return rate


def time_ppo(timesteps: int) -> float:
    from stable_baselines3 import PPO

    from agents.sb3 import load_hyperparams, make_vec_env

    params = load_hyperparams("ppo", ENV_ID)
    venv = make_vec_env(ENV_ID, int(params["n_envs"]), seed=0, env_kwargs={})
    model = PPO("MlpPolicy", venv, n_steps=params["n_steps"], batch_size=params["batch_size"], n_epochs=params["n_epochs"], device="cpu", seed=0)
    model.learn(params["n_steps"] * int(params["n_envs"]))  # warm-up: one update
    start = time.perf_counter()
    model.learn(timesteps, reset_num_timesteps=False)
    return timesteps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=3.0, help="measuring time per row (default: %(default)s)")
    parser.add_argument("--ppo-steps", type=int, default=100_000, help="PPO timesteps to time, 0 skips (default: %(default)s)")
    args = parser.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, numpy {np.__version__}, python {platform.python_version()}")
    rows = [("single env (gym.make)", time_single(args.seconds))]
    native = {n: time_vector(n, args.seconds) for n in (1, 64, 1024, 4096)}
    rows += [(f"native vector env N={n}", rate) for n, rate in native.items()]
    sync = time_vector(8, args.seconds, "sync")
    rows.append(("SyncVectorEnv N=8", sync))
    if args.ppo_steps > 0:
        rows.append(("PPO training (adapter, config n_envs)", time_ppo(args.ppo_steps)))
    print(f"\n| {'what':40s} | {'steps/s':>12s} |\n|{'-' * 42}|{'-' * 14}|")
    for name, rate in rows:
        print(f"| {name:40s} | {rate:12,.0f} |")
    single = rows[0][1]
    print("\n| ratio | value | target |\n|---|---|---|")
    print(f"| native N=4096 / SyncVectorEnv N=8 (per env-step) | {native[4096] / sync:,.0f}× | ≥ 50× |")
    print(f"| native N=4096 / single env | {native[4096] / single:,.0f}× | – |")
    print(f"| native N=4096 absolute | {native[4096]:,.0f} env-steps/s | ≥ 1,000,000 (floor 300,000) |")
    print(f"| single env absolute | {single:,.0f} steps/s | ≥ 10,000 (floor 5,000) |")


if __name__ == "__main__":
    main()
