"""Calibrate the E-Runner track's λ-μ curve to Fuse-thesis Tab. 15 (docs/calibration.md).

Tab. 15 gives the measured mean acceleration from 10 to 15 m/s of the E-Runner (front-wheel
drive, 280 N m motor limit): full throttle 3.32 m/s², SRC with λ* = 0.02/0.04/0.06/0.10 →
3.18/3.73/3.75/3.88 m/s². The thesis' own fitted curve (Fig. 62) is not legible, so a
Burckhardt curve μ = c1(1 − e^(−c2 λ)) − c3 λ is fitted here by Nelder–Mead on the squared
relative errors of the `tab15` scenario run with the `full_throttle` and `src` baselines.

    python -m tools.calibrate_tab15            # fit, print the table, write docs/calibration.md
    python -m tools.calibrate_tab15 --check    # only evaluate the committed curve
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the environments)
from agents.evaluation import rollout
from baselines.slip_control import FullThrottle, SlipRatioControl
from envs.core.roads.surfaces import Surface, burckhardt_surface
from envs.core.vehicles.presets import E_RUNNER_TRACK

SLIP_TARGETS = (0.02, 0.04, 0.06, 0.10)
MEASURED = {"full_throttle": 3.32, 0.02: 3.18, 0.04: 3.73, 0.06: 3.75, 0.10: 3.88}


def simulate(surface: Surface) -> dict:
    """Mean acceleration 10→15 m/s of each Tab. 15 row on `surface`."""
    throttle_env = gym.make_vec(
        "chassis/Traction-v0", num_envs=1, vectorization_mode="vector_entry_point", scenario="tab15", surface=surface
    )
    result = {
        "full_throttle": float(rollout(throttle_env, FullThrottle(throttle_env), seed=0).metrics["mean_accel"][0])
    }
    src_env = gym.make_vec(
        "chassis/Traction-v0",
        num_envs=len(SLIP_TARGETS),
        vectorization_mode="vector_entry_point",
        scenario="tab15",
        surface=surface,
    )
    src = SlipRatioControl(src_env, slip_target=np.array(SLIP_TARGETS)[:, None])
    accel = rollout(src_env, src, seed=0).metrics["mean_accel"]
    result.update({lam: float(a) for lam, a in zip(SLIP_TARGETS, accel)})
    return result


def loss(params: np.ndarray) -> float:
    c1, c2, c3 = params
    if not (0.3 < c1 < 2.0 and 5.0 < c2 < 500.0 and 0.0 <= c3 < c1):
        return 1e9
    sim = simulate(burckhardt_surface("fit", c1, c2, c3))
    return float(sum((sim[k] / MEASURED[k] - 1.0) ** 2 for k in MEASURED))


def nelder_mead(f, x0: np.ndarray, step: np.ndarray, iterations: int = 120) -> np.ndarray:
    """Plain Nelder–Mead (reflection, expansion, contraction, shrink)."""
    simplex = [x0] + [x0 + np.eye(len(x0))[i] * step[i] for i in range(len(x0))]
    values = [f(x) for x in simplex]
    for _ in range(iterations):
        order = np.argsort(values)
        simplex, values = [simplex[i] for i in order], [values[i] for i in order]
        centroid = np.mean(simplex[:-1], axis=0)
        reflected = centroid + (centroid - simplex[-1])
        fr = f(reflected)
        if fr < values[0]:
            expanded = centroid + 2.0 * (centroid - simplex[-1])
            fe = f(expanded)
            simplex[-1], values[-1] = (expanded, fe) if fe < fr else (reflected, fr)
        elif fr < values[-2]:
            simplex[-1], values[-1] = reflected, fr
        else:
            contracted = centroid + 0.5 * (simplex[-1] - centroid)
            fc = f(contracted)
            if fc < values[-1]:
                simplex[-1], values[-1] = contracted, fc
            else:
                simplex = [simplex[0] + 0.5 * (x - simplex[0]) for x in simplex]
                values = [values[0]] + [f(x) for x in simplex[1:]]
    return simplex[int(np.argmin(values))]


def table(surface: Surface) -> str:
    sim = simulate(surface)
    lines = ["| Tab. 15 row | measured [m/s²] | simulated [m/s²] | residual |", "|---|---|---|---|"]
    for key, measured in MEASURED.items():
        label = "full throttle" if key == "full_throttle" else f"SRC λ* = {key:.2f}"
        lines.append(f"| {label} | {measured:.2f} | {sim[key]:.3f} | {100 * (sim[key] / measured - 1):+.1f} % |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="evaluate the committed curve only")
    args = parser.parse_args()
    if args.check:
        print(table(E_RUNNER_TRACK))
        return
    best = nelder_mead(loss, np.array(E_RUNNER_TRACK.params[6:9]), np.array([0.05, 15.0, 0.05]))
    surface = burckhardt_surface("e_runner_track", *best)
    print(
        f"c1 = {best[0]:.4f}, c2 = {best[1]:.2f}, c3 = {best[2]:.4f}; "
        f"peak λ = {surface.slip_peak:.4f}, μmax = {surface.mu_max:.4f}"
    )
    print(table(surface))


if __name__ == "__main__":
    main()
