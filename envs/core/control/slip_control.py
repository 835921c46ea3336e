"""Slip ratio control law (SRC, Fuse-thesis Fig. 18, docs/design.md#slip-ratio-control), as pure batched functions.

The wheel-speed reference realising a slip target is V_w* = V/(1 − λ*) when driving and
V_w* = V(1 + λ*) when braking (`tires.wheel_speed_for_slip`). A PI controller on V_w* − V_w
per wheel, gains by pole placement on the nominal wheel model (J_n/r) dV_w/dt = T/r with a
double closed-loop pole at ω_n:

    T = K_p e + K_i ∫e,  K_p = 2 ζ ω_n J_n / r,  K_i = ω_n² J_n / r,
    J_n = J_w + (M / n_driven_wheels) r² (1 − |λ*|)

J_n is the inertia a driven wheel feels while the tire grips (its share of the car's mass
reflected through the radius, scaled by 1 − λ* because V = (1 − λ*) V_w). The baselines
(`baselines.slip_control`, `baselines.bang_bang`) and the friction-estimation run
(`envs.core.control.friction_estimation`) all use these two functions.
"""

from __future__ import annotations

import numpy as np

from envs.core.vehicles.presets import VehicleParams


def pole_placement_gains(
    nominal_inertia: np.ndarray, radius: float, natural_frequency: float, damping: float
) -> tuple[np.ndarray, np.ndarray]:
    """(K_p, K_i) = (2 ζ ω_n J_n / r, ω_n² J_n / r): a double pole at ω_n on (J_n/r) dV_w/dt = T/r."""
    if natural_frequency <= 0 or damping <= 0:
        raise ValueError(f"natural_frequency={natural_frequency} and damping={damping} must be positive")
    return 2.0 * damping * natural_frequency * nominal_inertia / radius, natural_frequency**2 * nominal_inertia / radius


def src_gains(
    vehicle: VehicleParams,
    axles: np.ndarray,
    slip_target: np.ndarray | float,
    natural_frequency: float,
    damping: float,
    driven_wheels: int,
) -> tuple[np.ndarray, np.ndarray]:
    """(K_p, K_i) per axle in `axles` [N m per m/s, N m per m] for a double pole at ω_n."""
    radius = vehicle.wheel_radius
    wheel_inertia = np.asarray(vehicle.wheel_inertia)[axles]
    nominal_inertia = wheel_inertia + vehicle.mass / driven_wheels * radius**2 * (1.0 - np.abs(slip_target))
    return pole_placement_gains(nominal_inertia, radius, natural_frequency, damping)


def pi_torque(
    error: np.ndarray, integral: np.ndarray, kp: np.ndarray, ki: np.ndarray, dt: float, torque_max: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """One PI step with conditional-integration anti-windup: (torque, new integral).

    The integrator holds while the output saturates and the error would push it further into
    saturation, so a saturated start does not overshoot.
    """
    proportional = kp * error
    candidate = integral + ki * error * dt
    output = proportional + candidate
    winding = ((output > torque_max) & (error > 0)) | ((output < -torque_max) & (error < 0))
    integral = np.clip(np.where(winding, integral, candidate), -torque_max, torque_max)
    return np.clip(proportional + integral, -torque_max, torque_max), integral
