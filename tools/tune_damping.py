"""Constant-damping sweep on PreviewSuspension-v0: the data behind the roughness schedule.

For each surface and speed, the passive tractor's twin is compared with the tractor under a
fixed damping c (through the valve): the improvement of RMS body acceleration and of RMS
dynamic tire force against c = 1.5e4 N s/m, mean over `episodes` roads. At field amplitudes
the half-car is linear (no end-stop contact), so the improvements do not depend on the
surface's roughness; they depend on the speed, which moves the road's band-limited
spectrum against the body modes.

    python -m tools.tune_damping
    python -m tools.tune_damping --surfaces pave pebble --speeds 5 10 --episodes 32
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the environments)
from agents.evaluation import rollout
from baselines.suspension import Passive
from envs.preview_suspension import SURFACE_NAMES

DAMPING = (1.2e4, 1.5e4, 1.8e4, 2.1e4, 2.4e4, 2.7e4, 3.0e4)


def sweep(surface: str, speed_kmh: float, episodes: int, seed: int) -> list[tuple[float, float]]:
    """(body-acceleration, tire-force) improvements [%] for each damping in DAMPING."""
    env = gym.make_vec(
        "chassis/PreviewSuspension-v0",
        num_envs=episodes,
        vectorization_mode="vector_entry_point",
        surface=surface,
        speed_kmh=speed_kmh,
    )
    out = []
    for damping in DAMPING:
        m = rollout(env, Passive(env, damping=damping), seed=seed).metrics
        out.append((float(np.mean(m["improvement_body_accel_pct"])), float(np.mean(m["improvement_tire_force_pct"]))))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--surfaces", nargs="+", default=list(SURFACE_NAMES), choices=SURFACE_NAMES, help="surfaces")
    parser.add_argument("--speeds", type=float, nargs="+", default=[3.0, 5.0, 8.0, 12.0, 15.0], help="speeds in km/h")
    parser.add_argument("--episodes", type=int, default=16, help="roads per cell")
    parser.add_argument("--seed", type=int, default=0, help="first road seed")
    args = parser.parse_args()
    header = " | ".join(f"c = {c:.2g}" for c in DAMPING)
    print(
        "Improvement of RMS body acceleration / RMS dynamic tire force against c = 1.5e4 N s/m [%]\n\n"
        f"| surface | speed [km/h] | {header} | best c |"
    )
    print("|---|---|" + "---|" * len(DAMPING) + "---|")
    for surface in args.surfaces:
        for speed in args.speeds:
            row = sweep(surface, speed, args.episodes, args.seed)
            best = DAMPING[int(np.argmax([body for body, _ in row]))]
            cells = " | ".join(f"{body:+.1f} / {tire:+.1f}" for body, tire in row)
            print(f"| {surface} | {speed:g} | {cells} | {best:.2g} |", flush=True)


if __name__ == "__main__":
    main()
