"""The friction-circle limit of accelerating or braking through an arc (Cornering-v0's oracle).

A point mass on an arc of radius R with friction μmax can use, along its path, only what the
friction circle leaves beside the centripetal demand: a_x = ±sqrt((μ g)² − (V²/R)²).
Integrated in time (RK4) from the entry speed until the arc's end, or until the mass stops
when braking, this gives the limit's exit speed, section time and mean longitudinal
acceleration (exit − entry speed over the time). Traction is capped where V²/R reaches μg:
beyond, the lateral demand alone uses the whole circle. The car's driving resistance
F_DR = a + b|V| + cV² (eq. 3-5, `longitudinal.driving_resistance`) acts on top of the tires:
it slows traction and helps braking, for the limit as for the car. Braking may end at a stop
speed above zero (the environment ends a braking episode there).
"""

from __future__ import annotations

import numpy as np

from envs.core.constants import GRAVITY
from envs.core.vehicles.longitudinal import driving_resistance


def path_acceleration(
    speed: np.ndarray,
    radius: np.ndarray,
    mu: np.ndarray,
    sign: np.ndarray | float,
    resistance: tuple[float, float, float],
) -> np.ndarray:
    """dV/dt [m/s²] along the arc at speed V ≥ 0 (negative speeds count as 0): what the friction
    circle leaves beside V²/R, ±sqrt((μ g)² − (V²/R)²) (sign +1 traction, −1 braking), minus
    the driving resistance per unit mass (`resistance` = (a, b, c)/M, its constant part on
    until the stop)."""
    speed = np.maximum(speed, 0.0)
    lateral = speed**2 / radius
    grip = np.sqrt(np.maximum((mu * GRAVITY) ** 2 - lateral**2, 0.0))
    return sign * grip - driving_resistance(speed, resistance, 1.0)


def arc_limit(
    entry_speed: np.ndarray,
    radius: np.ndarray,
    mu: np.ndarray,
    length: np.ndarray,
    braking: np.ndarray,
    resistance: tuple[float, float, float] = (0.0, 0.0, 0.0),
    stop_speed: float = 0.0,
    dt: float = 1e-3,
) -> dict[str, np.ndarray]:
    """Exit speed [m/s], section time [s] and mean longitudinal acceleration [m/s²] (negative
    when braking) of the friction-circle limit on arcs (N,); `braking` (N,) bool;
    `resistance` the driving resistance per unit mass (a/M [m/s²], b/M [1/s], c/M [1/m]). The last step
    is cut where the arc ends or, braking, the speed reaches `stop_speed` (linear
    interpolation); a traction run only ends at the arc's end."""
    sign = np.where(braking, -1.0, 1.0)
    speed = np.asarray(entry_speed, dtype=np.float64).copy()
    distance, time = np.zeros_like(speed), np.zeros_like(speed)
    running = np.ones(speed.shape, dtype=bool)
    exit_speed, exit_time = speed.copy(), np.zeros_like(speed)
    for _ in range(int(1e6)):
        k1 = path_acceleration(speed, radius, mu, sign, resistance)
        k2 = path_acceleration(speed + 0.5 * dt * k1, radius, mu, sign, resistance)
        k3 = path_acceleration(speed + 0.5 * dt * k2, radius, mu, sign, resistance)
        k4 = path_acceleration(speed + dt * k3, radius, mu, sign, resistance)
        new_speed = speed + dt * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
        new_distance = distance + 0.5 * dt * (speed + np.maximum(new_speed, 0.0))
        # Fraction of the step at which the arc ends or the speed crosses the stop speed.
        to_end = np.where(
            new_distance > distance, (length - distance) / np.maximum(new_distance - distance, 1e-12), np.inf
        )
        to_stop = np.where(
            braking & (new_speed < stop_speed), (speed - stop_speed) / np.maximum(speed - new_speed, 1e-12), np.inf
        )
        fraction = np.minimum(to_end, to_stop)
        ends = running & (fraction <= 1.0)
        exit_speed = np.where(ends, np.maximum(speed + fraction * (new_speed - speed), 0.0), exit_speed)
        exit_time = np.where(ends, time + fraction * dt, exit_time)
        running &= ~ends
        if not running.any():
            break
        speed, distance, time = new_speed, new_distance, time + dt
    mean_accel = (exit_speed - entry_speed) / np.maximum(exit_time, 1e-12)
    return {"exit_speed": exit_speed, "section_time": exit_time, "mean_long_accel": mean_accel}
