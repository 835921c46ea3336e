"""Frames of Cornering-v0 drawn with highway-env's graphics.

The track becomes a highway-env road network (`envs.highway.track`), its lanes drawn with
`LaneGraphics` over friction patches shaded by μmax; the car is a highway-env `Vehicle`
drawn by `VehicleGraphics` at the planar model's pose, with its travelled path; an inset
shows each tire's force on its friction circle (radius μmax N, wheel frame, forward up).
highway-env draws y downwards; the frame is flipped so that left turns turn left. Headless
rendering needs `SDL_VIDEODRIVER=offscreen` (or unset): `dummy` gives black frames.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
import pygame  # noqa: E402  (installed with highway-env as pygame-ce)
from highway_env.road.graphics import LaneGraphics, WorldSurface  # noqa: E402
from highway_env.road.road import Road  # noqa: E402
from highway_env.vehicle.graphics import VehicleGraphics  # noqa: E402
from highway_env.vehicle.kinematics import Vehicle  # noqa: E402

from envs.core.roads.track import Track, segment_point  # noqa: E402
from envs.core.tires.combined_slip import workload  # noqa: E402
from envs.highway.track import highway_lanes, road_network  # noqa: E402

WIDTH, HEIGHT = 640, 420
#: Pixels per metre.
SCALING = 14.0
INSET_RADIUS = 26
#: μmax → patch colour: slippery blue-grey to dry grey.
LOW_MU, HIGH_MU = (0.2, 1.0)


def _patch_colour(mu: float) -> tuple[int, int, int]:
    t = float(np.clip((mu - LOW_MU) / (HIGH_MU - LOW_MU), 0.0, 1.0))
    return tuple(int(a + t * (b - a)) for a, b in zip((90, 120, 170), (110, 110, 110)))


def _draw_patches(surface: WorldSurface, track: Track, width: float) -> None:
    """Each segment's lane area as a polygon shaded by its μmax."""
    for k in np.flatnonzero(track.length[0] > 0):
        along = np.linspace(0.0, track.length[0, k], 40)
        start = [np.full_like(along, getattr(track, name)[0, k]) for name in ("start_x", "start_y", "start_heading")]
        x, y, h = segment_point(*start, np.full_like(along, track.curvature[0, k]), along)
        nx, ny = -np.sin(h), np.cos(h)
        left = [surface.pos2pix(a, b) for a, b in zip(x + nx * width / 2, y + ny * width / 2)]
        right = [surface.pos2pix(a, b) for a, b in zip(x - nx * width / 2, y - ny * width / 2)]
        pygame.draw.polygon(surface, _patch_colour(track.mu_max[0, k]), left + right[::-1])


def _draw_friction_circles(canvas: pygame.Surface, task: Any, i: int) -> None:
    """Four circles laid out like the wheels (front up), each with its force vector."""
    record = task.last_record
    origin = np.array([WIDTH - 3 * INSET_RADIUS - 16, 3 * INSET_RADIUS + 8])
    for wheel, (col, row) in enumerate(((-1, -1), (1, -1), (-1, 1), (1, 1))):
        centre = origin + np.array([col, row]) * (INSET_RADIUS + 6)
        pygame.draw.circle(canvas, (230, 230, 230), centre, INSET_RADIUS, 1)
        if record is None:
            continue
        mu = task.tire.mu_max[i, wheel]
        fx, fy = record.fx[i, wheel] / mu, record.fy[i, wheel] / mu
        # Wheel frame: forward is up, left is left on the inset (FL at the top left).
        tip = centre + INSET_RADIUS * np.array([-fy, -fx])
        eta = float(workload(record.fx[i, wheel], record.fy[i, wheel], mu))
        colour = (90, 220, 90) if eta < 0.98 else (240, 200, 60) if eta <= 1.0 + 1e-6 else (240, 80, 60)
        pygame.draw.line(canvas, colour, centre, tip, 3)


def render_frame(task: Any, i: int) -> np.ndarray:
    """RGB frame (HEIGHT, WIDTH, 3) of sub-env i: road, friction patches, car, path, tires."""
    pygame.init()
    width = task.config["lane_width"]
    track = task.track.take(slice(i, i + 1))
    surface = WorldSurface((WIDTH, HEIGHT), 0, pygame.Surface((WIDTH, HEIGHT)))
    surface.scaling = SCALING
    state = task.state
    position = np.array([state.x[i], state.y[i]])
    surface.move_display_window_to(position)
    surface.fill((40, 90, 40))
    _draw_patches(surface, track, width)
    for lane in highway_lanes(track, 0, width):  # highway-env's lane markings over the patches
        LaneGraphics.display(lane, surface)
    road = Road(network=road_network(track, 0, width))
    steps, kept = int(task.steps[i]), task.trail.shape[1]
    trail = np.roll(task.trail[i], -(steps % kept + 1), axis=0)[-min(steps + 1, kept) :]  # oldest first
    if len(trail) > 1:
        pygame.draw.lines(surface, (250, 120, 40), False, [surface.pos2pix(x, y) for x, y in trail], 2)
    car = Vehicle(road, position, float(state.heading[i]), float(task.speed[i]))
    car.LENGTH, car.WIDTH = task.car.wheelbase + 1.0, task.car.track_front + 0.2
    VehicleGraphics.display(car, surface, offscreen=True)
    canvas = pygame.transform.flip(surface, False, True)
    _draw_friction_circles(canvas, task, i)
    font = pygame.font.Font(None, 20)
    direction = "traction" if task.sign[i] > 0 else "braking"
    lines = (
        f"{direction}  t = {task.steps[i] * task.dt:.2f} s",
        f"V = {task.speed[i]:.2f} m/s  e_y = {task.lateral[i]:+.2f} m",
        f"mu_max = {task.tire.mu_max[i].mean():.2f}  workload = {task.episode.workload[i].mean():.3f}",
    )
    for k, text in enumerate(lines):
        canvas.blit(font.render(text, True, (255, 255, 255)), (8, 8 + 18 * k))
    return np.ascontiguousarray(pygame.surfarray.array3d(canvas).transpose(1, 0, 2))
