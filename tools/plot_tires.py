"""Draw the tire library's curves (Fuse-thesis Fig. 10, 37, 38, 44 style) into one PNG.

    python tools/plot_tires.py [--out tires.png] [--lambda-p0 0.16] [--phi 0.8]

Panels: (a) the λ-Method's optimal slip angle α(θ) and slip ratio λ(θ) for a force direction θ
(eqs. 5-1..5-9, Fig. 37/38); (b) the direction error and (c) the workload η of those pairs on
each tire model (Fig. 44: the brush model misses the direction); (d) the friction force of
each model over λ at several slip angles (η(λ) at fixed α, Fig. 10). Method:
`envs/core/tires/combined_slip.py`, docs/design.md#combined-slip.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from envs.core.tires.combined_slip import (  # noqa: E402
    TIRE_MODELS,
    TireParams,
    coasting_direction,
    optimal_slip_pair,
    tire_forces,
    workload,
)

SLIP_ANGLES = (0.0, 0.05, 0.1, 0.2)


def draw(lambda_p0: float, phi: float) -> plt.Figure:
    theta = np.linspace(0.0, np.pi, 361)
    degrees = np.rad2deg(theta)
    slip, alpha = optimal_slip_pair(theta, lambda_p0)
    params = TireParams(np.ones(theta.size), np.full(theta.size, lambda_p0), np.full(theta.size, phi))
    fig, axes = plt.subplots(2, 2, figsize=(11.0, 8.0))
    ax = axes[0, 0]
    ax.plot(degrees, alpha, label="slip angle α [rad]")
    ax.plot(degrees, slip, label="slip ratio λ [-]")
    ax.axvline(np.rad2deg(coasting_direction(lambda_p0)), color="0.5", ls=":", label="coasting (λ = 0)")
    ax.set_title(f"(a) λ-Method optimal pair, λp0 = {lambda_p0:g}")
    for model in TIRE_MODELS:
        fx, fy = tire_forces(model, slip, alpha, params)
        error = np.rad2deg(np.angle(np.exp(1j * (np.arctan2(fy, fx) - theta))))
        axes[0, 1].plot(degrees, error, label=model)
        axes[1, 0].plot(degrees, workload(fx, fy, 1.0), label=model)
    axes[0, 1].set_title(f"(b) direction error of the λ-Method pair, φ = {phi:g}")
    axes[0, 1].set_ylabel("force direction − θ [°]")
    axes[1, 0].set_title("(c) workload η of the λ-Method pair")
    axes[1, 0].set_ylabel("η = |F| / (μmax N)")
    for ax in (axes[0, 0], axes[0, 1], axes[1, 0]):
        ax.set_xlabel("wanted force direction θ [°] (0 traction, 90 lateral, 180 braking)")
    lam = np.linspace(-0.6, 0.6, 601)
    styles = dict(zip(TIRE_MODELS, ("-", "--", ":")))
    row = TireParams(np.ones(1), np.full(1, lambda_p0), np.full(1, phi))
    for k, angle in enumerate(SLIP_ANGLES):
        for model in TIRE_MODELS:
            fx, fy = tire_forces(model, lam, np.full(lam.size, angle), row)
            axes[1, 1].plot(lam, workload(fx, fy, 1.0), styles[model], color=f"C{k}")
    # Legend: colour = slip angle, line style = tire model.
    for k, angle in enumerate(SLIP_ANGLES):
        axes[1, 1].plot([], [], color=f"C{k}", label=f"α = {angle:g} rad")
    for model in TIRE_MODELS:
        axes[1, 1].plot([], [], styles[model], color="k", label=model)
    axes[1, 1].set_title("(d) workload over λ at fixed slip angles")
    axes[1, 1].set_xlabel("slip ratio λ [-]")
    axes[1, 1].set_ylabel("η [-]")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="tires.png", help="PNG to write (default: %(default)s)")
    parser.add_argument("--lambda-p0", type=float, default=0.16, help="peak slip ratio λp0 (default: %(default)s)")
    parser.add_argument("--phi", type=float, default=0.8, help="stiffness ratio φ (default: %(default)s)")
    args = parser.parse_args()
    if not 0.0 < args.lambda_p0 < 0.5 or not 0.0 < args.phi <= 5.0:
        print(
            f"error: --lambda-p0 must be in (0, 0.5) and --phi in (0, 5], got {args.lambda_p0} and {args.phi}",
            file=sys.stderr,
        )
        return 2
    out = Path(args.out)
    fig = draw(args.lambda_p0, args.phi)
    handle, temp = tempfile.mkstemp(dir=out.resolve().parent, suffix=".png")
    os.close(handle)
    fig.savefig(temp, dpi=110)
    plt.close(fig)
    os.replace(temp, out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
