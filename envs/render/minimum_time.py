"""rgb_array frames of MinimumTime-v0: the true and the prior μmax(X) along the whole track,
the car (wheels coloured by slip) and the finish line, and the speed so far against the
oracle's braking-limit target."""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from envs.core.roads.surfaces import map_mu_max  # noqa: E402
from envs.core.tires.curves import slip_ratio  # noqa: E402
from envs.render.figure import figure_frame  # noqa: E402


def render_frame(task: Any, i: int) -> np.ndarray:
    """One frame (H, W, 3) uint8 of sub-env i."""
    x, speed = float(task.state.position[i]), float(task.state.speed[i])
    episode = task.episode.take([i])
    x_final, v_final, v_peak = float(episode.x_final[0]), float(episode.v_final[0]), float(task.progress.v_peak[i])
    grid = np.linspace(-2.0, x_final + 4.0, 400)
    true_mu = map_mu_max(episode.true_segments, episode.true_default, grid[None, :])[0]
    prior_mu = map_mu_max(episode.prior_segments, episode.prior_default, grid[None, :])[0]
    fig, (ax_road, ax_speed) = plt.subplots(2, 1, figsize=(6.4, 4.8), gridspec_kw={"height_ratios": [1.2, 1]})
    ax_road.fill_between(grid, 0.0, true_mu, color="tab:green", alpha=0.35, step="mid", label="true μmax(X)")
    ax_road.plot(grid, prior_mu, "k--", lw=1.2, label="prior map")
    ax_road.axvline(x_final, color="tab:red", lw=2, label="finish")
    wheel_speed = task.arrays.radius * task.state.wheel_speed[i]
    slips = slip_ratio(wheel_speed, np.full(2, speed))
    top = 1.05 * max(true_mu.max(), prior_mu.max())
    ax_road.add_patch(
        Rectangle((x - task.car.l_rear - 0.4, 0.8 * top), task.car.wheelbase + 0.8, 0.12 * top, color="0.2")
    )
    for j, offset in enumerate(task.arrays.axle_offset):
        # Markers stay round whatever the axes' aspect.
        ax_road.plot([x + offset], [0.8 * top], "o", ms=11, color=plt.cm.plasma(min(abs(slips[j]) / 0.3, 1.0)))
    ax_road.set_xlim(grid[0], grid[-1])
    ax_road.set_ylim(0.0, top * 1.05)
    ax_road.set_ylabel("μmax")
    ax_road.legend(fontsize=7, loc="lower left")
    ax_road.set_title(
        f"t = {task.steps[i] * task.dt:.2f} s   V = {speed:.2f} m/s   target {v_final:.2f} m/s at {x_final:.1f} m"
    )
    ax_speed.barh([1], [speed], color="tab:blue", label="V")
    ax_speed.barh([0], [v_final], color="tab:red", label="V_f target")
    ax_speed.barh([2], [v_peak], color="0.6", label="peak V so far")
    ax_speed.set_yticks([0, 1, 2], ["target", "speed", "peak"])
    ax_speed.set_xlabel("m/s   (wheel colour: |λ|)")
    ax_speed.set_xlim(0.0, max(12.0, v_peak * 1.1))
    return figure_frame(fig)
