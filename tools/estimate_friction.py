"""Run the friction-estimation pass of MinimumTime-v0 on a scenario's road and show the map.

    python tools/estimate_friction.py [--scenario tab4] [--plot estimation.png]

Prints each slip sweep's segment (x_start, x_end, μ̂max) against the true μmax, the largest
error one ΔX = 3 m away from the patch edges (the ±0.05 criterion of
docs/design.md#reference-numbers) and, with --plot,
draws μ̂(t) over the front wheels' position with the true and the estimated map (thesis
Fig. 27–29 style). Method: docs/design.md#friction-estimation, `envs/core/control/friction_estimation.py`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from envs.config import build_vehicle  # noqa: E402
from envs.core.control.friction_estimation import EstimationSettings, estimate_friction_map  # noqa: E402
from envs.core.roads.surfaces import map_mu_max, road_from_segments  # noqa: E402
from envs.minimum_time import ESTIMATION_MARGIN, make_config  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        "--scenario", default="tab4", choices=("tab4", "tab6", "tab7"), help="road (default: %(default)s)"
    )
    parser.add_argument("--plot", default=None, metavar="PNG", help="save a plot of the run")
    args = parser.parse_args()
    config = make_config({"scenario": args.scenario})
    vehicle = build_vehicle(config)
    patches = np.array([config["friction_map"] or [(0.0, 0.0, 0.0)]])
    road = road_from_segments(patches, np.array([config["mu_default"][0]]), vehicle.lambda_p0)
    x_final = config["x_final"][0]
    settings = EstimationSettings()
    estimate, _ = estimate_friction_map(
        road, vehicle, x_final + ESTIMATION_MARGIN + vehicle.l_front, settings, record=True
    )
    print(f"{args.scenario}: {x_final:g} m, ΔX = V_ref/K2 = {settings.resolution:g} m")
    print("| x_start [m] | x_end [m] | μ̂max | true μmax at the centre |\n|---|---|---|---|")
    for (start, end, mu), trusted in zip(estimate.segments[0], estimate.trusted[0]):
        centre = 0.5 * (max(start, 0.0) + end)
        truth = map_mu_max(patches, np.array([config["mu_default"][0]]), np.array([[centre]]))[0, 0]
        print(f"| {start:.2f} | {end:.2f} | {mu:.3f}{'' if trusted else ' (copied: below min_speed)'} | {truth:.2f} |")
    x = np.linspace(0.0, x_final, 601)
    error = np.abs(
        map_mu_max(estimate.segments, estimate.mu_default, x[None])
        - map_mu_max(patches, np.array([config["mu_default"][0]]), x[None])
    )[0]
    edges = [e for p in patches[0] if p[0] < p[1] for e in p[:2]]
    away = np.all([np.abs(x - e) >= settings.resolution for e in edges], axis=0) if edges else np.ones_like(x, bool)
    print(f"largest |μ̂ − μmax| one ΔX away from the patch edges: {error[away].max():.3f}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        traces = estimate.traces
        fig, ax = plt.subplots(figsize=(8, 4))
        ax.plot(traces["front_position"][:, 0], traces["mu_estimate"][:, 0], lw=0.8, label="μ̂ = F̂/N̂ (front wheel)")
        ax.plot(x, map_mu_max(patches, np.array([config["mu_default"][0]]), x[None])[0], "k", label="true μmax")
        ax.plot(x, map_mu_max(estimate.segments, estimate.mu_default, x[None])[0], "r--", label="estimated map")
        ax.set_xlabel("front wheel position X [m]")
        ax.set_ylabel("μ")
        ax.set_xlim(0, x_final)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
