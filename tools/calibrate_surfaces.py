"""Calibrate the PreviewSuspension-v0 surfaces to Lee-thesis Table 10 (docs/calibration.md).

Table 10 gives the simulated passive RMS body acceleration per surface: pebble 0.32429 >
grass 0.19148 > offroad 0.12386 > bush 0.04606 > pave 0.03415 m/s². Each surface is an ISO
8608 random profile, G_d(n) = G_d(n0)(n/n0)^(−2); its roughness G_d(n0) is fitted here
through the simulation: the passive tractor at the default 8 km/h on `episodes` roads per
surface. At these amplitudes the half-car is linear (no end-stop contact, no tire lift-off),
so the RMS acceleration scales with √G_d(n0) and G ← G (target / simulated)² converges in
one or two passes.

    python -m tools.calibrate_surfaces            # fit and print the new SURFACES table
    python -m tools.calibrate_surfaces --check    # only evaluate the committed table
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the environments)
import envs.preview_suspension as suspension
from agents.evaluation import rollout
from baselines.suspension import Passive
from envs.core.roads.profiles import ISO_CLASSES

#: Lee-thesis Table 10, passive RMS body acceleration [m/s²].
TABLE10_PASSIVE = {"pave": 0.03415, "bush": 0.04606, "offroad": 0.12386, "grass": 0.19148, "pebble": 0.32429}


def simulate(surface: str, episodes: int, seed: int) -> float:
    """Mean passive RMS body acceleration [m/s²] on `surface` at the default speed."""
    env = gym.make_vec(
        "chassis/PreviewSuspension-v0", num_envs=episodes, vectorization_mode="vector_entry_point", surface=surface
    )
    return float(np.mean(rollout(env, Passive(env), seed=seed).metrics["rms_body_accel"]))


def iso_class(g0: float) -> str:
    """The ISO 8608 class whose band (a factor 4 around its geometric mean) holds g0."""
    for name, mean in ISO_CLASSES.items():
        if g0 < 2.0 * mean:
            return name
    return "E+"


def table(episodes: int, seed: int) -> str:
    lines = [
        "| surface | G_d(n0) [m³] | ISO 8608 class | Table 10 [m/s²] | simulated [m/s²] | residual |",
        "|---|---|---|---|---|---|",
    ]
    for name, target in TABLE10_PASSIVE.items():
        g0 = suspension.SURFACES[name][0]
        sim = simulate(name, episodes, seed)
        lines.append(
            f"| {name} | {g0:.3g} | {iso_class(g0)} | {target:.5f} | {sim:.5f} | {100 * (sim / target - 1):+.1f} % |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="evaluate the committed table only")
    parser.add_argument("--episodes", type=int, default=32, help="roads per surface")
    parser.add_argument("--seed", type=int, default=0, help="first road seed")
    args = parser.parse_args()
    if not args.check:
        for _ in range(2):
            for name, target in TABLE10_PASSIVE.items():
                g0, waviness = suspension.SURFACES[name]
                sim = simulate(name, args.episodes, args.seed)
                suspension.SURFACES[name] = (float(f"{g0 * (target / sim) ** 2:.3g}"), waviness)
        print("SURFACES =", {name: value for name, value in suspension.SURFACES.items()})
    print(table(args.episodes, args.seed))


if __name__ == "__main__":
    main()
