"""Wheel rotational dynamics and the motor's torque lag (docs/design.md#wheel-and-motor), one implementation
shared by the straight-line car (`longitudinal.py`) and the single-wheel tire rig
(`tire_rig.py`).

Per wheel, in rim-speed form V_w = r ω:  (J/r²) dV_w/dt = T/r − F_x(V_w).

The wheel mode is stiff at low speed: its time constant J V / (r² N ∂μ/∂λ) is about 0.5 ms
per m/s on asphalt. The update is therefore semi-implicit: the tire force is linearised in
the wheel speed (only its stabilising, non-negative slope k = ∂F_x/∂V_w), which is
unconditionally stable for that mode and exact at equilibrium, so substeps of several ms
stay accurate. The motor torque follows its command with a first-order lag τ, integrated
exactly for a command held over the substep, within the motor's limits |T| ≤ T_max,
|T ω| ≤ P_max, fading to 0 motoring torque over the last SPEED_FADE of the maximum speed
(`motor_torque_limit`, shared by the straight-line and the planar car).
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

#: Fraction of the maximum speed over which motoring torque fades to zero (field weakening
#: stand-in); a hard cut would make a spinning wheel chatter at the speed limit.
SPEED_FADE = 0.05


class MotorLimits(Protocol):
    """The motor data `motor_torque_limit` reads, per axle or per wheel (broadcastable
    against the wheel speeds): `longitudinal.VehicleArrays`, `planar.PlanarGeometry`."""

    @property
    def torque_max(self) -> np.ndarray: ...  # [N m], zero on undriven axles

    @property
    def power_max(self) -> np.ndarray: ...  # [W]

    @property
    def speed_max(self) -> np.ndarray: ...  # wheel speed where the torque has faded to 0 [rad/s]

    @property
    def fade_gain(self) -> np.ndarray: ...  # `fade_gain(speed_max)`


def fade_gain(speed_max: np.ndarray) -> np.ndarray:
    """1 / (SPEED_FADE · ω_max): the slope [s/rad] of the torque fade below the maximum speed."""
    return 1.0 / (SPEED_FADE * speed_max)


def motor_torque_limit(wheel_speed: np.ndarray, motor: MotorLimits) -> np.ndarray:
    """Motoring torque limit min(T_max, P_max/|ω|), faded to 0 near the maximum speed; ω
    [rad/s] broadcast against the motor's per-axle or per-wheel limits."""
    abs_speed = np.abs(wheel_speed)
    limit = np.minimum(motor.torque_max, motor.power_max / np.maximum(abs_speed, 1e-6))
    fade = np.minimum(np.maximum(motor.fade_gain * (motor.speed_max - abs_speed), 0.0), 1.0)
    return limit * fade


def lag_factors(dt: float, time_constant: float) -> tuple[float, float]:
    """(e^(−dt/τ), the mean of the exponential response over dt): the lag's exact update."""
    lag = math.exp(-dt / time_constant)
    return lag, time_constant / dt * (1.0 - lag)


def lagged_torque(torque: np.ndarray, target: np.ndarray, lag: float, lag_mean: float) -> tuple[np.ndarray, np.ndarray]:
    """(torque at the end of the substep, its mean over the substep) under a held target."""
    gap = torque - target
    return target + gap * lag, target + gap * lag_mean


def implicit_wheel_change(
    drive_force: np.ndarray,
    tire_force: np.ndarray,
    stiffness: np.ndarray,
    wheel_mass: np.ndarray,
    dt: float,
    grip: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """(change of the rim speed V_w over dt, the tire force at its end).

    drive_force = T/r, wheel_mass = J/r², stiffness = max(∂F_x/∂V_w, 0). The linearised end
    force F + k ΔV_w must not pass the curve's peak (a step across the knee of a steep curve
    would extrapolate the tangent); where it is capped at ±grip the wheel sees the cap.
    """
    change = dt * (drive_force - tire_force) / (wheel_mass + dt * stiffness)
    force_end = np.minimum(np.maximum(tire_force + stiffness * change, -grip), grip)
    return dt * (drive_force - force_end) / wheel_mass, force_end
