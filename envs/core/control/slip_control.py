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
(`envs.core.control.friction_estimation`) all use these two functions; `src_loop_response` is the closed loop's
frequency response, for the extremum-seeking baselines' demodulation phases.
"""

from __future__ import annotations

import numpy as np

from envs.core.tires.curves import wheel_speed_for_slip
from envs.core.vehicles.presets import VehicleParams

#: The tire rig's loops (TireWorkload-v0's baselines and slip-target action mode): the SRC's double pole
#: [rad/s], well below the 200 rad/s motor lag and the 500 Hz control rate, and the steering loop's gain [1/s].
RIG_SRC_NATURAL_FREQUENCY = 60.0
RIG_STEER_GAIN = 30.0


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


def src_loop_response(
    natural_frequency: float, damping: float, frequency: float, inertia_ratio: float = 1.0
) -> complex:
    """The SRC's closed-loop response V_w/V_w* at `frequency` [Hz] (s = j2πf), complex.

    The PI with the gains of `pole_placement_gains` on a wheel that feels ρ = `inertia_ratio` times the
    nominal inertia J_n the gains were placed on:

        (K_p s + K_i) / (ρ J_n/r s² + K_p s + K_i) = (2ζω_n s + ω_n²) / (ρ s² + 2ζω_n s + ω_n²)

    (ρ = 1: the nominal double pole at ω_n). Its angle is the loop's phase (negative: a lag).
    """
    s = 2j * np.pi * frequency
    wn = natural_frequency
    return (2 * damping * wn * s + wn**2) / (inertia_ratio * s**2 + 2 * damping * wn * s + wn**2)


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


def src_torque(
    speed: np.ndarray,
    wheel_speed: np.ndarray,
    slip_target: np.ndarray | float,
    integral: np.ndarray,
    kp: np.ndarray,
    ki: np.ndarray,
    dt: float,
    torque_max: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """One control step of the SRC loop (Fig. 18) from measured speeds: (torque, new integral).

    speed V [m/s], broadcast against wheel_speed r·ω (N, A) [m/s], as the sensors give them ((N, 1) on the
    straight-line car, each wheel's contact speed (N, 4) on the planar car, (N,) on the tire rig); the reference
    V_w* = `wheel_speed_for_slip`(V, λ*) (λ* < 0 brakes: V(1 + λ*)) and the PI `pi_torque` on V_w* − V_w. The
    `src` baseline, the bang-bang baselines, the Cornering-v0 and TireWorkload-v0 baselines and the inner loops of
    the slip-target action modes (the longitudinal envs', Cornering-v0's, TireWorkload-v0's) run this function.
    """
    error = wheel_speed_for_slip(speed, slip_target) - wheel_speed
    return pi_torque(error, integral, kp, ki, dt, torque_max)


def slip_angle_rate_command(
    slip_angle: np.ndarray, slip_angle_target: np.ndarray, gain: float, rate_max: float
) -> np.ndarray:
    """The tire rig's proportional steering loop: rate = gain·(α* − α), within ±rate_max [rad/s]."""
    return np.clip(gain * (slip_angle_target - slip_angle), -rate_max, rate_max)


def tire_rig_command(
    measured: dict[str, np.ndarray],
    slip_target: np.ndarray,
    slip_angle_target: np.ndarray | None,
    integral: np.ndarray,
    gains: tuple[np.ndarray, np.ndarray],
    steer_gain: float,
    dt: float,
    torque_max: float,
    steer_rate_max: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One control step of the tire rig's loops towards (λ*, α*) from the measured `speed`, `wheel_speed` and
    `slip_angle` (a decoded observation): the SRC (`src_torque`, `gains` = (K_p, K_i)) and, unless α* is None
    (α prescribed), the steering loop (`slip_angle_rate_command` at `steer_gain`). Returns the actuator command
    (N, 1 or 2), torque / torque_max and steering rate / steer_rate_max, and the new integral. The TireWorkload-v0
    baselines and that env's slip-target action mode run this function."""
    torque, integral = src_torque(
        measured["speed"], measured["wheel_speed"], slip_target, integral, *gains, dt, torque_max
    )
    columns = [torque / torque_max]
    if slip_angle_target is not None:
        rate = slip_angle_rate_command(measured["slip_angle"], slip_angle_target, steer_gain, steer_rate_max)
        columns.append(rate / steer_rate_max)
    return np.stack(columns, axis=1), integral


#: Largest ω_n·dt of the SRC at which the rig's loops are checked to hold. The PI on the wheel's own inertia, sampled at
#: dt with a fast drive, has the closed loop z² − (2 − 2a − a²) z + (1 − 2a), a = ω_n·dt, stable only while
#: a < 2√2 − 2 ≈ 0.83; 0.8 leaves a margin.
SRC_SAMPLED_LIMIT = 0.8


def rig_loops_stable(natural_frequency: float, steer_gain: float, dt: float) -> bool:
    """Whether the rig's loops, designed in continuous time, hold at the control period dt: the SRC while
    ω_n·dt ≤ SRC_SAMPLED_LIMIT and the steering loop without overshoot while steer_gain·dt ≤ 1 (steer_gain 0: no
    steering loop)."""
    return natural_frequency * dt <= SRC_SAMPLED_LIMIT and steer_gain * dt <= 1.0


def sliding_mode_slip_torque(
    slip: np.ndarray,
    slip_target: np.ndarray | float,
    wheel_speed: np.ndarray,
    body_accel: np.ndarray,
    road_force: np.ndarray,
    inertia: np.ndarray,
    radius: float,
    reaching_rate: float,
    boundary_layer: float,
) -> np.ndarray:
    """Sliding-mode slip ratio control (Kawabe-1997) while driving: the torque T [N m] per wheel.

    Slip λ = 1 − V/V_w of a wheel J ω̇ = T − r F on a body accelerating at V̇ (V_w = r ω):

        dλ/dt = [(1 − λ) (r/J)(T − r F) − V̇] / V_w

    On the sliding surface S = λ − λ*, the equivalent control (dS/dt = 0, λ* constant) and the
    switching term that makes dS/dt = −η sat(S/Φ) (saturated in the boundary layer |S| < Φ):

        T = r F̂ + J V̇ / (r (1 − λ)) − J V_w / (r (1 − λ)) · η sat(S/Φ)

    F̂ the estimate of the road force, η the reaching rate [1/s], Φ the boundary layer. Inside the
    layer S decays at η/Φ [1/s]; outside it λ moves towards λ* at η. The caller clips T to the motor.
    """
    surface = slip - slip_target
    grip = np.maximum(1.0 - slip, 0.05)  # 1 − λ; floored: a wheel spinning at λ → 1
    switching = np.clip(surface / boundary_layer, -1.0, 1.0)
    scale = inertia / (radius * grip)
    return radius * road_force + scale * (body_accel - np.maximum(wheel_speed, 0.1) * reaching_rate * switching)
