"""rgb_array frames of StickSlip-v0: the mass on its rail with the reference, the tracking error
at micrometre scale, and the friction's Stribeck curve with the mass's operating point."""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from envs.core.plants.friction import LuGreParams, stribeck_force  # noqa: E402
from envs.core.plants.positioning import reference  # noqa: E402
from envs.render.figure import figure_frame  # noqa: E402


def render_frame(task: Any, i: int) -> np.ndarray:
    """One frame (H, W, 3) uint8 of sub-env i."""
    t = task.steps[i : i + 1] * task.dt
    x_ref = float(reference(task.moves[i : i + 1], t)[0][0])
    x, v = float(task.state.position[i]), float(task.state.velocity[i])
    error_um = (x_ref - x) * 1e6
    fig, (ax_rail, ax_error, ax_friction) = plt.subplots(
        3, 1, figsize=(6.4, 6.0), gridspec_kw={"height_ratios": [1, 0.8, 1.6]}
    )
    span = max(1.0, 1.2 * float(np.abs(task.moves[i, :, 2]).sum()))
    ax_rail.axhline(0.0, color="0.4")
    ax_rail.add_patch(Rectangle((x - 0.03 * span, -0.3), 0.06 * span, 0.6, color="tab:blue"))
    ax_rail.axvline(x_ref, color="tab:red", ls="--", label="reference")
    ax_rail.set_xlim(-span, span)
    ax_rail.set_ylim(-1, 1)
    ax_rail.set_yticks([])
    ax_rail.legend(fontsize=8, loc="upper right")
    ax_rail.set_title(f"t = {t[0]:.3f} s   x = {x:+.6f} m   v = {v:+.2e} m/s")
    ax_error.barh([0], [error_um], color="tab:red" if abs(error_um) > 10 else "tab:green")
    limit = max(10.0, 1.5 * abs(error_um))
    ax_error.set_xlim(-limit, limit)
    ax_error.set_yticks([])
    ax_error.set_xlabel(f"tracking error e = x_d − x: {error_um:+.3f} µm")
    p = task.params
    lugre = LuGreParams(
        p["sigma0"][i], p["sigma1"][i], p["sigma2"][i], p["coulomb"][i], p["static"][i], p["stribeck_velocity"][i]
    )
    speeds = np.linspace(-0.01, 0.01, 401)
    ax_friction.plot(speeds, stribeck_force(speeds, lugre), color="0.3", label="steady-state friction (Stribeck)")
    ax_friction.plot(
        [np.clip(v, -0.01, 0.01)],
        [float(stribeck_force(np.array([v]), lugre)[0])],
        "o",
        color="tab:blue",
        label="mass now",
    )
    ax_friction.set_xlabel("velocity [m/s]")
    ax_friction.set_ylabel("friction [N]")
    ax_friction.grid(alpha=0.3)
    ax_friction.legend(fontsize=8)
    return figure_frame(fig)
