"""Straight-line EV with in-wheel motors (docs/design.md#longitudinal-car, Fuse-thesis §3, §4).

State of a batch of N cars (arrays, leading axis = environment):
    position X (N,), speed V (N,), wheel_speed ω (N, 2), motor_torque T (N, 2).
Wheel columns are (front, rear). Driving straight on a map μmax(X), the two wheels of an axle
see the same road and the same command, so each column is one wheel and the axle force is
twice its force (a split-μ road would need four columns).

Equations (per wheel j):
    J_j ω̇_j = T_j − r F_xj,  F_xj = μ_j(λ_j) N_j                               (wheel)
    M V̇ = 2 Σ_j F_xj − F_DR(V),  Ẋ = V,  F_DR = a + b|V| + cV²                  (body, eq. 3-5)
    N_f = ½[(l_r/l)Mg − (h_g/l)(F_all − F_DR)](1 + DF)                            (eq. 4-4)
    N_r = ½[(l_f/l)Mg + (h_g/l)(F_all − F_DR)](1 + DF),  DF = K_DF V²            (eq. 4-5)
    T: first-order lag τ towards the command, |T| ≤ T_max, |T ω| ≤ P_max, fading to 0 motoring
    torque over the last 5 % below the motor's maximum speed.

Integration: the wheel and motor updates of `envs.core.tires.wheel` (semi-implicit wheel, exact motor
lag), accurate at the default 2 ms step against a 0.04 ms reference (tests/test_longitudinal.py).
The load transfer's algebraic loop (N depends on F_all, which depends on N) is solved in closed
form each substep.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs.core.batch import BatchState, batch_field
from envs.core.constants import GRAVITY
from envs.core.roads.surfaces import MU_MAX, SLIP_PEAK, RoadBatch, friction_coefficient, surface_at
from envs.core.tires.curves import slip_ratio_and_slope
from envs.core.tires.wheel import fade_gain, implicit_wheel_change, lag_factors, lagged_torque, motor_torque_limit
from envs.core.vehicles.presets import VehicleParams

WHEELS_PER_AXLE = 2.0


@dataclass(frozen=True)
class VehicleArrays:
    """VehicleParams as broadcastable arrays, computed once per environment."""

    mass: float
    radius: float
    inertia: np.ndarray  # (2,)
    torque_max: np.ndarray  # (2,) zero on undriven axles
    power_max: np.ndarray  # (2,)
    speed_max: np.ndarray  # (2,)
    time_constant: float
    axle_offset: np.ndarray  # (2,) axle position relative to the CG [m]
    load_static: np.ndarray  # (2,) per-wheel static load share ½(l_r/l, l_f/l) M g
    load_gain: np.ndarray  # (2,) per-wheel ∂N/∂(F_all − F_DR) = ½(−h/l, +h/l)
    drag: tuple[float, float, float]
    downforce_coeff: float
    wheel_mass: np.ndarray  # (2,) J / r², the wheel's inertia as a mass at the contact patch
    inv_radius: float
    inv_mass: float
    fade_gain: np.ndarray  # (2,) 1 / (SPEED_FADE · ω_max), `wheel.fade_gain`

    @classmethod
    def from_params(cls, p: VehicleParams) -> "VehicleArrays":
        driven = np.asarray(p.driven, dtype=np.float64)
        load_static, load_gain = load_coefficients(p)
        return cls(
            mass=p.mass,
            radius=p.wheel_radius,
            inertia=np.asarray(p.wheel_inertia, dtype=np.float64),
            torque_max=np.asarray(p.motor_torque_max, dtype=np.float64) * driven,
            power_max=np.asarray(p.motor_power_max, dtype=np.float64),
            speed_max=np.asarray(p.motor_speed_max, dtype=np.float64),
            time_constant=p.motor_time_constant,
            axle_offset=np.array([p.l_front, -p.l_rear]),
            load_static=load_static,
            load_gain=load_gain,
            drag=p.drag,
            downforce_coeff=p.downforce_coeff,
            wheel_mass=np.asarray(p.wheel_inertia, dtype=np.float64) / p.wheel_radius**2,
            inv_radius=1.0 / p.wheel_radius,
            inv_mass=1.0 / p.mass,
            fade_gain=fade_gain(np.asarray(p.motor_speed_max, dtype=np.float64)),
        )


@dataclass
class LongitudinalState(BatchState):
    """Mutable batch state; `step` updates it in place. Wheel columns: front, rear axle."""

    position: np.ndarray = batch_field()
    speed: np.ndarray = batch_field()
    wheel_speed: np.ndarray = batch_field((2,))
    motor_torque: np.ndarray = batch_field((2,))

    def set_rolling(self, index: np.ndarray, speed: np.ndarray, radius: float) -> None:
        """Start rows `index` at `speed` with free-rolling wheels and zero torque."""
        self.position[index] = 0.0
        self.speed[index] = speed
        self.wheel_speed[index] = (speed / radius)[:, None]
        self.motor_torque[index] = 0.0


@dataclass
class StepRecord:
    """What the sensors and metrics need from one control step (values at its last substep)."""

    slip: np.ndarray  # (N, 2)
    tire_force: np.ndarray  # (N, 2) per wheel [N]
    normal_load: np.ndarray  # (N, 2) per wheel [N]
    mu_max: np.ndarray  # (N, 2) peak friction of the surface under each wheel
    slip_peak: np.ndarray  # (N, 2) slip at that peak
    mean_accel: np.ndarray  # (N,) ΔV / Δt over the control step [m/s²]


def driving_resistance(
    speed: np.ndarray, drag: tuple[float, float, float], direction: np.ndarray | float | None = None
) -> np.ndarray:
    """F_DR = a + b|V| + cV² opposing the motion (eq. 3-5), as a·s + (b + c|V|)V for drag =
    (a, b, c) (`VehicleParams.drag`, `VehicleArrays.drag`, or the same per unit mass for an
    acceleration). The constant part's direction s is sign(V), zero at standstill, unless
    given: the planar car smooths it, tanh(V/0.1 m/s), so that a stopped car is not pushed
    backwards; the arc limit, which only moves forward, keeps s = 1 until it stops. The one
    implementation of eq. 3-5: the cars, the oracles, the environments' checks and the
    highway-env feed-forward all call it."""
    a, b, c = drag
    return a * (np.sign(speed) if direction is None else direction) + (b + c * np.abs(speed)) * speed


def load_coefficients(p: VehicleParams) -> tuple[np.ndarray, np.ndarray]:
    """(static, gain), each (2,) for a wheel of the (front, rear) axle: the static load
    ½(l_r/l, l_f/l) M g and ∂N/∂(F_all − F_DR) = ½(−h_g/l, +h_g/l) of eqs. 4-4, 4-5."""
    wheelbase = p.wheelbase
    static = 0.5 * p.mass * GRAVITY * np.array([p.l_rear / wheelbase, p.l_front / wheelbase])
    gain = 0.5 * p.cg_height / wheelbase * np.array([-1.0, 1.0])
    return static, gain


def transferred_loads(net_force: np.ndarray, static: np.ndarray, gain: np.ndarray) -> np.ndarray:
    """Wheel loads static + gain · (F_all − F_DR) for net longitudinal forces (N,) [N] with
    `load_coefficients` (per wheel, or repeated per wheel of a four-wheel car): eqs. 4-4,
    4-5 before the downforce factor (1 + K_DF V²), the one place of the longitudinal load
    transfer (`load_transfer` here, `planar.normal_loads`)."""
    return static + gain * net_force[:, None]


def load_transfer(speed: np.ndarray, resistance: np.ndarray, v: VehicleArrays) -> tuple[np.ndarray, np.ndarray]:
    """Per-wheel normal load as an affine function of the total tire force F_all.

    Returns (base, gain) with N = base + gain · F_all, shapes (N, 2) and (N, 2) or (2,)
    (eqs. 4-4, 4-5: N_f,r = ½[(l_r,f/l)Mg ∓ (h_g/l)(F_all − F_DR)](1 + K_DF V²)).
    """
    base = transferred_loads(-resistance, v.load_static, v.load_gain)
    if v.downforce_coeff == 0.0:
        return base, v.load_gain
    aero = (1.0 + v.downforce_coeff * speed * speed)[:, None]
    return aero * base, aero * v.load_gain


def normal_loads(total_force: np.ndarray, speed: np.ndarray, resistance: np.ndarray, v: VehicleArrays) -> np.ndarray:
    """Per-wheel normal loads N_f, N_r for a given total tire force F_all (eqs. 4-4, 4-5)."""
    base, gain = load_transfer(speed, resistance, v)
    return np.maximum(base + gain * total_force[:, None], 0.0)


def consistent_normal_loads(mu: np.ndarray, speed: np.ndarray, resistance: np.ndarray, v: VehicleArrays) -> np.ndarray:
    """Loads that satisfy N = base + gain·F_all with F_all = 2 Σ_j μ_j N_j, in closed form."""
    base, gain = load_transfer(speed, resistance, v)
    numerator = np.add.reduce(mu * base, axis=1)
    denominator = 1.0 - WHEELS_PER_AXLE * np.add.reduce(mu * gain, axis=1)
    total = WHEELS_PER_AXLE * numerator / denominator
    return np.maximum(base + gain * total[:, None], 0.0)


def step(
    v: VehicleArrays,
    state: LongitudinalState,
    torque_command: np.ndarray,
    road: RoadBatch,
    dt: float,
    n_substeps: int,
) -> StepRecord:
    """Advance the batch by n_substeps × dt under a constant torque command (N, 2) [N m].

    The command is clipped to the motor limits at every substep. Updates `state` in place.
    """
    lag, lag_mean = lag_factors(dt, v.time_constant)
    speed_start = state.speed
    for _ in range(n_substeps):
        surface = surface_at(road, state.position[:, None] + v.axle_offset)
        speed = state.speed
        slip, dslip = slip_ratio_and_slope(v.radius * state.wheel_speed, speed[:, None])
        mu, dmu = friction_coefficient(slip, surface, road.magic, road.burck)
        resistance = driving_resistance(speed, v.drag)
        load = consistent_normal_loads(mu, speed, resistance, v)
        force = mu * load

        limit = motor_torque_limit(state.wheel_speed, v)
        target = np.minimum(np.maximum(torque_command, -limit), limit)
        state.motor_torque, torque_mean = lagged_torque(state.motor_torque, target, lag, lag_mean)
        stiffness = np.maximum(load * dmu * dslip, 0.0)
        wheel_change, force_end = implicit_wheel_change(
            torque_mean * v.inv_radius, force, stiffness, v.wheel_mass, dt, surface[..., MU_MAX] * load
        )
        state.wheel_speed = state.wheel_speed + wheel_change * v.inv_radius
        state.speed = speed + dt * v.inv_mass * (WHEELS_PER_AXLE * np.add.reduce(force_end, axis=1) - resistance)
        state.position = state.position + dt * state.speed
    return StepRecord(
        slip=slip,
        tire_force=force_end,
        normal_load=load,
        mu_max=surface[..., MU_MAX],
        slip_peak=surface[..., SLIP_PEAK],
        mean_accel=(state.speed - speed_start) * (1.0 / (dt * n_substeps)),
    )


@dataclass
class IdealState(BatchState):
    """Point-mass car of the physical limit (the oracle).

    position, speed: (N,); total_force: (N,) last total tire force, the warm start of the
    load-transfer fixed point.
    """

    position: np.ndarray = batch_field()
    speed: np.ndarray = batch_field()
    total_force: np.ndarray = batch_field()


def ideal_acceleration(ideal: IdealState, road: RoadBatch, v: VehicleArrays) -> np.ndarray:
    """Acceleration of the limit car; updates its force warm start.

    Every wheel delivers min(μmax N, motor limit / r): the most the road and its motor allow.
    The motor limit is taken at the no-slip wheel speed V/r (an upper bound: slip only lowers
    a power-limited torque). N depends on the force through load transfer; the fixed point
    (a contraction, factor ≈ μ h_g/l < 0.4) is iterated twice from the last force.
    """
    surface = surface_at(road, ideal.position[:, None] + v.axle_offset)
    motor_force = motor_torque_limit(ideal.speed[:, None] * v.inv_radius, v) * v.inv_radius
    resistance = driving_resistance(ideal.speed, v.drag)
    base, gain = load_transfer(ideal.speed, resistance, v)
    road_grip = surface[..., MU_MAX]
    total = ideal.total_force
    for _ in range(2):
        load = np.maximum(base + gain * total[:, None], 0.0)
        total = WHEELS_PER_AXLE * np.add.reduce(np.minimum(road_grip * load, motor_force), axis=1)
    ideal.total_force = total
    return (total - resistance) * v.inv_mass


def ideal_step(ideal: IdealState, road: RoadBatch, v: VehicleArrays, dt: float) -> None:
    """Advance the limit car by dt (Heun's method), in place."""
    accel = ideal_acceleration(ideal, road, v)
    trial = IdealState(ideal.position + dt * ideal.speed, ideal.speed + dt * accel, ideal.total_force)
    accel_trial = ideal_acceleration(trial, road, v)
    ideal.position = ideal.position + 0.5 * dt * (ideal.speed + trial.speed)
    ideal.speed = ideal.speed + 0.5 * dt * (accel + accel_trial)
    ideal.total_force = trial.total_force
