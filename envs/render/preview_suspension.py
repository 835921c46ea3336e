"""rgb_array frames of PreviewSuspension-v0: the tractor over the road in side view (body
pitched, front axle on its suspension, the LiDAR's preview samples), the damping the valve
sets within its range, and the body acceleration against the passive twin's."""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from envs.core.roads.profiles import profile_at  # noqa: E402
from envs.render.figure import figure_frame  # noqa: E402

#: Vertical exaggeration of the side view: road and body motions are centimetres.
EXAGGERATION = 10.0
WHEEL_RADIUS = (0.55, 0.85)  # drawn front and rear wheel radii [m]


def render_frame(task: Any, i: int) -> np.ndarray:
    """One frame (H, W, 3) uint8 of sub-env i of a `PreviewSuspensionTask`."""
    tractor = task.tractor_params
    x_front = float(task.front_position()[i])
    x_rear = x_front - tractor.wheelbase
    fig, (ax_side, ax_valve) = plt.subplots(2, 1, figsize=(7.2, 5.0), gridspec_kw={"height_ratios": [3, 1]})
    road_x = np.linspace(x_rear - 2.0, x_front + task.distances[-1] + 1.0, 300)
    road_z, _ = profile_at(task.heights[i : i + 1], task.road_dx, road_x[None, :])
    ax_side.fill_between(road_x, -1.0, EXAGGERATION * road_z[0], color="0.75")
    ax_side.plot(road_x, EXAGGERATION * road_z[0], color="0.3", lw=1)
    state = task.state
    heave, pitch, axle = (EXAGGERATION * float(v[i, 0]) for v in (state.heave, state.pitch, state.axle))
    a, b = tractor.cg_to_front, tractor.cg_to_rear
    x_cg = x_front - a
    body_base = 1.2 + heave
    corners = np.array([[x_cg - b - 0.6, 0.0], [x_cg + a + 1.4, 0.0], [x_cg + a + 1.4, 0.9], [x_cg - b - 0.6, 1.6]])
    corners[:, 1] += body_base + pitch * (corners[:, 0] - x_cg)
    ax_side.add_patch(Polygon(corners, color="tab:green", alpha=0.8))
    ax_side.add_patch(Circle((x_front, WHEEL_RADIUS[0] + axle), WHEEL_RADIUS[0], color="0.15"))
    rear_height = EXAGGERATION * float(state.heave[i, 0] - b * state.pitch[i, 0])
    ax_side.add_patch(Circle((x_rear, WHEEL_RADIUS[1] + rear_height), WHEEL_RADIUS[1], color="0.15"))
    attach = body_base + pitch * a
    ax_side.plot(
        [x_front, x_front], [WHEEL_RADIUS[0] + axle, attach], color="tab:orange", lw=4, label="front suspension"
    )
    under = float(profile_at(task.heights[i : i + 1], task.road_dx, np.array([[x_front]]))[0][0, 0])
    samples = x_front + task.distances
    sensor = (x_cg + a + 1.4, attach + 0.9)
    for xs, h in zip(samples[::4], task.scan[i, ::4]):
        ax_side.plot([sensor[0], xs], [sensor[1], EXAGGERATION * (under + h)], color="tab:red", lw=0.4, alpha=0.6)
    ax_side.plot(samples, EXAGGERATION * (under + task.scan[i]), ".", color="tab:red", ms=3, label="LiDAR preview")
    ax_side.set_xlim(road_x[0], road_x[-1])
    ax_side.set_ylim(-1.0, 4.5)
    ax_side.set_aspect("equal")
    ax_side.set_yticks([])
    ax_side.set_xlabel(f"road position [m]   (heights ×{EXAGGERATION:g})")
    ax_side.legend(fontsize=7, loc="upper left")
    t = task.steps[i] * task.dt
    deflection = 1e3 * float(task.last.compression[i, 0])
    ax_side.set_title(f"t = {t:.2f} s   V = {3.6 * task.speed[i]:.1f} km/h   deflection {deflection:+.1f} mm")
    valve = task.valve
    ax_valve.barh([1], [task.damping[i, 0]], color="tab:orange", height=0.6)
    ax_valve.axvline(tractor.passive_damping, color="0.3", ls="--", lw=1)
    ax_valve.set_xlim(0, 1.05 * valve.damping_max)
    accel = task.last.body_accel[i]
    ax_valve.barh([0], [abs(accel[0]) * valve.damping_max / 3.0], color="tab:blue", height=0.6)
    ax_valve.barh([-1], [abs(accel[1]) * valve.damping_max / 3.0], color="0.6", height=0.6)
    ax_valve.set_yticks(
        [1, 0, -1],
        [f"c = {task.damping[i, 0]:.0f} N s/m", f"|a| = {abs(accel[0]):.2f} m/s²", f"passive {abs(accel[1]):.2f}"],
        fontsize=8,
    )
    ax_valve.set_xticks([])
    return figure_frame(fig)
