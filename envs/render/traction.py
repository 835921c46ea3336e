"""rgb_array frames of Traction-v0: the road's friction map around the car, the wheels coloured
by slip, and each driven wheel's operating point on the λ-μ curve of the surface under it."""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from envs.core.roads.surfaces import MU_MAX, RoadBatch, friction_coefficient, surface_at  # noqa: E402
from envs.core.tires.curves import slip_ratio  # noqa: E402
from envs.render.figure import figure_frame  # noqa: E402

VIEW_BEHIND, VIEW_AHEAD = 6.0, 14.0  # m of road shown around the car


def _row(road: RoadBatch, i: int) -> RoadBatch:
    return road.take(np.array([i]))


def render_frame(task: Any, i: int) -> np.ndarray:
    """One frame (H, W, 3) uint8 of sub-env i."""
    x = float(task.state.position[i])
    road = _row(task.road, i)
    fig, (ax_road, ax_curve) = plt.subplots(2, 1, figsize=(6.4, 4.8), gridspec_kw={"height_ratios": [1, 1.3]})
    # Road strip coloured by μmax.
    grid = np.linspace(x - VIEW_BEHIND, x + VIEW_AHEAD, 200)
    mu = surface_at(road, grid[None, :])[0, :, MU_MAX]
    ax_road.imshow(mu[None, :], extent=(grid[0], grid[-1], -1.0, 1.0), aspect="auto", cmap="RdYlGn", vmin=0.0, vmax=1.3)
    length = task.car.wheelbase + 1.0
    ax_road.add_patch(Rectangle((x - task.car.l_rear - 0.5, -0.35), length, 0.7, color="0.2", alpha=0.8))
    wheel_speed = task.arrays.radius * task.state.wheel_speed[i]
    slips = slip_ratio(wheel_speed, np.full(2, task.state.speed[i]))
    for j, offset in enumerate(task.arrays.axle_offset):
        colour = plt.cm.plasma(min(abs(slips[j]) / 0.5, 1.0))
        ax_road.add_patch(Circle((x + offset, -0.35), 0.3, color=colour))
        ax_road.add_patch(Circle((x + offset, 0.35), 0.3, color=colour))
    ax_road.set_ylim(-1, 1)
    ax_road.set_yticks([])
    ax_road.set_xlabel("X [m] (colour: μmax of the road; wheels: |λ|)")
    ax_road.set_title(f"t = {task.steps[i] * task.dt:.2f} s   V = {task.state.speed[i]:.2f} m/s")
    # λ-μ curves under each driven wheel with the operating points.
    positions = x + task.arrays.axle_offset
    surfaces = surface_at(road, positions[None, :])[0]
    lam = np.linspace(0.0, 1.0, 200)
    for j in task.driven:
        curve, _ = friction_coefficient(lam, surfaces[j])
        label = "front" if j == 0 else "rear"
        ax_curve.plot(lam, curve, label=f"μ(λ) under {label} wheel")
        point, _ = friction_coefficient(np.array([slips[j]]), surfaces[j])
        ax_curve.plot([slips[j]], point, "o", ms=8)
    ax_curve.set_xlabel("slip ratio λ")
    ax_curve.set_ylabel("μ = F_x / N")
    ax_curve.set_xlim(-0.05, 1.0)
    ax_curve.set_ylim(0.0, 1.4)
    ax_curve.grid(alpha=0.3)
    ax_curve.legend(fontsize=8)
    return figure_frame(fig)
