"""rgb_array frames of TireWorkload-v0: the tire's force on its friction circle with the wanted
direction, and a top view of the wheel with its velocity and slip."""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from envs.core.tires.combined_slip import workload  # noqa: E402
from envs.core.tires.curves import slip_ratio  # noqa: E402
from envs.render.figure import figure_frame  # noqa: E402

#: The wheel seen from above in plot coordinates (heading up): width 0.35, length 1.
WHEEL_OUTLINE = np.array([[-0.175, -0.5], [0.175, -0.5], [0.175, 0.5], [-0.175, 0.5]])


def render_frame(task: Any, i: int) -> np.ndarray:
    """One frame (H, W, 3) uint8 of sub-env i."""
    drawn = task.conditions
    fx, fy = task.episode.fx[i], task.episode.fy[i]
    mu = task.tire.mu_max[i]
    slip = float(slip_ratio(task.state.wheel_speed[i : i + 1], drawn.speed[i : i + 1])[0])
    alpha = float(task.state.slip_angle[i])
    fig, (ax_circle, ax_wheel) = plt.subplots(1, 2, figsize=(8.0, 4.2))
    # Friction circle in the wheel frame: x along the heading (traction up), y to the left.
    ax_circle.add_patch(Circle((0.0, 0.0), 1.0, fill=False, lw=1.5, color="0.3"))
    if task.steered:
        theta = drawn.theta[i]
        ax_circle.plot(
            [0.0, -np.sin(theta)],
            [0.0, np.cos(theta)],
            "--",
            color="tab:green",
            label=f"wanted θ = {np.rad2deg(theta):.0f}°",
        )
    else:
        ax_circle.axhline(0.0, color="tab:green", ls="--", lw=0.8, label="traction" if drawn.forward[i] else "braking")
    ax_circle.annotate(
        "", xy=(-fy / mu, fx / mu), xytext=(0.0, 0.0), arrowprops=dict(arrowstyle="-|>", color="tab:red", lw=2.5)
    )
    ax_circle.plot([], [], color="tab:red", lw=2.5, label=f"F/(μmax N), η = {workload(fx, fy, mu):.3f}")
    ax_circle.set_xlim(-1.25, 1.25)
    ax_circle.set_ylim(-1.25, 1.25)
    ax_circle.set_aspect("equal")
    ax_circle.set_xlabel("← lateral F_y (left)")
    ax_circle.set_ylabel("longitudinal F_x (traction ↑)")
    ax_circle.legend(fontsize=8, loc="lower left")
    ax_circle.set_title(f"{task.model} tire, t = {task.steps[i] * task.dt:.2f} s")
    # Top view, same axes as the circle: heading up, the wheel frame's +y to the left. The
    # velocity is at −α from the heading: (cos α, −sin α) in the wheel frame.
    ax_wheel.add_patch(Polygon(WHEEL_OUTLINE, closed=True, color="0.25"))
    ax_wheel.annotate(
        "",
        xy=(0.9 * np.sin(alpha), 0.9 * np.cos(alpha)),
        xytext=(0.0, 0.0),
        arrowprops=dict(arrowstyle="-|>", color="tab:blue", lw=2),
    )
    ax_wheel.text(
        -1.15,
        -1.05,
        f"λ = {slip:+.3f}\nα = {alpha:+.3f} rad\nV = {drawn.speed[i]:.1f} m/s, N = {drawn.normal_load[i]:.0f} N",
        fontsize=9,
        va="bottom",
    )
    ax_wheel.set_xlim(-1.2, 1.2)
    ax_wheel.set_ylim(-1.2, 1.2)
    ax_wheel.set_aspect("equal")
    ax_wheel.set_xticks([])
    ax_wheel.set_yticks([])
    ax_wheel.set_title("wheel (grey) and its velocity (blue)")
    return figure_frame(fig)
