"""Planar four-wheel vehicle with in-wheel motors and combined-slip tires (docs/design.md#planar-car,
Fuse-thesis chapters 5–6: the FPEV2-Kanon's cornering experiments).

State per row: position (x, y) and heading ψ in the world frame, body velocities v_x
(forward) and v_y (left), yaw rate r, steering angle δ of the front wheels, and per wheel
(FL, FR, RL, RR) the rim speed V_w = r_w ω and the motor torque.

Per wheel i at (x_i, y_i) in the body frame (front x_i = l_f, rear −l_r; left y_i = +t/2):
the contact-point velocity (v_x − r y_i, v_y + r x_i), turned into the wheel frame by the
wheel's steering angle (δ at the front, 0 at the rear), gives the slip angle
α_i = −atan2(v_lat, v_long) (α > 0: heading counter-clockwise from the velocity, f_y > 0;
`envs.core.tires.combined_slip`) and the slip ratio λ_i = (V_w − |V_i|)/max(V_w, |V_i|)
(eq. 2-15). The tire library gives (f_x, f_y) per unit load; loads follow the quasi-static
longitudinal and lateral load transfer of the previous substep's accelerations
(per wheel the straight-line car's eqs. 4-4, 4-5 with F_all − F_DR = m a_x,
`longitudinal.transferred_loads`, without downforce; per side ±m a_y h w_axle/t, the lateral
transfer shared between the axles in proportion to their static loads [assumed]).

Body: m(v̇_x − r v_y) = ΣF_x − F_drag, m(v̇_y + r v_x) = ΣF_y, I_z ṙ = Σ(x_i F_y,i − y_i F_x,i).
Wheels: (J/r_w²) V̇_w = T/r_w − F_x,wheel with the semi-implicit update of `envs.core.tires.wheel`
(shared with the straight-line car and the tire rig); motor torque with the same first-order
lag and the same limits |T| ≤ min(T_max, P_max/|ω|), faded near the top speed
(`envs.core.tires.wheel.motor_torque_limit`, evaluated at the step's start); undriven
axles have no torque. Steering (EPS, `envs.core.vehicles.steering`): the command is an angle in
±δ_max, followed at most at a rate δ̇_max, ideally or through a friction-loaded column.
Body velocities are updated semi-implicitly after the wheels; positions from the new
velocities.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs.core.batch import BatchState, batch_field
from envs.core.tires.combined_slip import TireParams, longitudinal_slope, tire_forces
from envs.core.tires.curves import slip_ratio_and_slope
from envs.core.tires.wheel import fade_gain, implicit_wheel_change, lag_factors, lagged_torque, motor_torque_limit
from envs.core.vehicles.longitudinal import driving_resistance, load_coefficients, transferred_loads
from envs.core.vehicles.presets import VehicleParams
from envs.core.vehicles.steering import SteeringColumn, SteeringParams

#: Speed floor [m/s] under which slip angles are not defined (the car is nearly stopped); the
#: driving resistance's constant part is smoothed over it.
SPEED_FLOOR = 0.1
#: Lateral and yaw acceleration residuals [m/s², rad/s²] at which the steady turn is solved.
RESIDUAL_TOLERANCE = 1e-9


@dataclass
class PlanarState(BatchState):
    """Mutable batch state: (N,) body arrays, (N, 4) wheel arrays (FL, FR, RL, RR), the
    previous substep's body-frame accelerations (for the load transfer), and the steering
    actuator's reference, column rate and bristle state (`envs.core.vehicles.steering`)."""

    x: np.ndarray = batch_field()
    y: np.ndarray = batch_field()
    heading: np.ndarray = batch_field()
    vx: np.ndarray = batch_field()
    vy: np.ndarray = batch_field()
    yaw_rate: np.ndarray = batch_field()
    steer: np.ndarray = batch_field()
    wheel_speed: np.ndarray = batch_field((4,))
    motor_torque: np.ndarray = batch_field((4,))
    ax: np.ndarray = batch_field()
    ay: np.ndarray = batch_field()
    steer_reference: np.ndarray = batch_field()
    steer_rate: np.ndarray = batch_field()
    steer_bristle: np.ndarray = batch_field()

    @classmethod
    def rolling(cls, num_envs: int, speed: np.ndarray | float) -> "PlanarState":
        """Driving straight along x at `speed` [m/s] with free-rolling wheels."""
        state = cls.zeros(num_envs)
        state.vx[:] = speed
        state.wheel_speed[:] = state.vx[:, None]
        return state


@dataclass(frozen=True)
class PlanarGeometry:
    """Wheel positions in the body frame and per-wheel constants of a VehicleParams, each (4,)
    in the order FL, FR, RL, RR. The motor fields are those `motor_torque_limit` reads; the
    load fields those of `normal_loads`."""

    wheel_x: np.ndarray
    wheel_y: np.ndarray
    wheel_mass: np.ndarray  # J/r² per wheel [kg]
    torque_max: np.ndarray  # zero on undriven axles
    power_max: np.ndarray
    speed_max: np.ndarray  # wheel speed ω where the motor torque has faded to 0 [rad/s]
    fade_gain: np.ndarray
    load_static: np.ndarray  # static load [N] (`longitudinal.load_coefficients`)
    load_gain: np.ndarray  # ∂N/∂(m a_x) [-]
    lateral_gain: np.ndarray  # ∂N/∂(m a_y) [-]: ∓ h w_axle / t, the left wheels unloaded

    @classmethod
    def of(cls, vehicle: VehicleParams) -> "PlanarGeometry":
        lf, lr = vehicle.l_front, vehicle.l_rear
        tf, tr = vehicle.track_front / 2, vehicle.track_rear / 2
        per_wheel = lambda axles: np.repeat(np.asarray(axles, dtype=np.float64), 2)  # noqa: E731
        speed_max = per_wheel(vehicle.motor_speed_max)
        load_static, load_gain = load_coefficients(vehicle)
        share_front = vehicle.l_rear / vehicle.wheelbase
        lateral_front = vehicle.cg_height * share_front / vehicle.track_front
        lateral_rear = vehicle.cg_height * (1.0 - share_front) / vehicle.track_rear
        return cls(
            np.array([lf, lf, -lr, -lr]),
            np.array([tf, -tf, tr, -tr]),
            per_wheel(vehicle.wheel_inertia) / vehicle.wheel_radius**2,
            per_wheel(vehicle.motor_torque_max) * per_wheel(vehicle.driven),
            per_wheel(vehicle.motor_power_max),
            speed_max,
            fade_gain(speed_max),
            per_wheel(load_static),
            per_wheel(load_gain),
            np.array([-lateral_front, lateral_front, -lateral_rear, lateral_rear]),
        )


def normal_loads(vehicle: VehicleParams, geometry: PlanarGeometry, ax: np.ndarray, ay: np.ndarray) -> np.ndarray:
    """Wheel loads (N, 4) [N] from the body-frame accelerations (quasi-static transfer): the
    longitudinal part of `longitudinal.transferred_loads` at F_all − F_DR = m a_x, plus the
    lateral part (a_y > 0, turning left, loads the right-hand wheels)."""
    loads = transferred_loads(vehicle.mass * ax, geometry.load_static, geometry.load_gain)
    return np.maximum(loads + geometry.lateral_gain * (vehicle.mass * ay)[:, None], 0.0)


def wheel_kinematics(
    vx: np.ndarray, vy: np.ndarray, yaw_rate: np.ndarray, steer_angle: np.ndarray, geometry: PlanarGeometry
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(wheel-frame longitudinal speed, contact speed |V_i|, slip angle α_i, steer angle δ_i),
    each (N, 4), from body velocities, yaw rate and front steering angle (N,): the model's
    own kinematics, and a controller's from measured signals."""
    u = vx[:, None] - yaw_rate[:, None] * geometry.wheel_y
    v = vy[:, None] + yaw_rate[:, None] * geometry.wheel_x
    steer = np.zeros_like(u)
    steer[:, :2] = steer_angle[:, None]
    cos_d, sin_d = np.cos(steer), np.sin(steer)
    longitudinal = cos_d * u + sin_d * v
    lateral = -sin_d * u + cos_d * v
    speed = np.hypot(longitudinal, lateral)
    slip_angle = -np.arctan2(lateral, np.maximum(longitudinal, SPEED_FLOOR))
    return longitudinal, speed, slip_angle, steer


def to_body_frame(steer: np.ndarray, force_x: np.ndarray, force_y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Wheel-frame tire forces (N, 4) turned by the wheels' steering angles into the body frame."""
    cos_d, sin_d = np.cos(steer), np.sin(steer)
    return cos_d * force_x - sin_d * force_y, sin_d * force_x + cos_d * force_y


def yaw_moment(geometry: PlanarGeometry, body_x: np.ndarray, body_y: np.ndarray) -> np.ndarray:
    """Σ(x_i F_y,i − y_i F_x,i) about the CG [N m], (N,)."""
    return (geometry.wheel_x * body_y - geometry.wheel_y * body_x).sum(axis=1)


def smoothed_resistance(vehicle: VehicleParams, vx: np.ndarray) -> np.ndarray:
    """The driving resistance (eq. 3-5, `longitudinal.driving_resistance`) at forward speed
    v_x, its constant part smoothed over SPEED_FLOOR so a stopped car is not pushed backwards."""
    return driving_resistance(vx, vehicle.drag, np.tanh(vx / SPEED_FLOOR))


@dataclass(frozen=True)
class PlanarRecord(BatchState):
    """Means over a step's substeps (N, 4), for sensors, rewards, metrics and plots."""

    fx: np.ndarray = batch_field((4,))  # wheel-frame forces per unit load
    fy: np.ndarray = batch_field((4,))
    load: np.ndarray = batch_field((4,))
    slip: np.ndarray = batch_field((4,))
    slip_angle: np.ndarray = batch_field((4,))


def planar_step(
    model: str,
    vehicle: VehicleParams,
    geometry: PlanarGeometry,
    steering: SteeringParams | SteeringColumn,
    state: PlanarState,
    tire: TireParams,
    torque_command: np.ndarray,
    steer_command: np.ndarray,
    dt: float,
    n_substeps: int,
) -> PlanarRecord:
    """Advance the batch by n_substeps of dt, in place. torque_command (N, 4) [N m] and
    steer_command (N,) [rad] are held over the step; tire (N, 4) per-wheel parameters (the
    track's μmax under each wheel)."""
    lag, lag_mean = lag_factors(dt, vehicle.motor_time_constant)
    limit = motor_torque_limit(state.wheel_speed / vehicle.wheel_radius, geometry)
    target = np.clip(torque_command, -limit, limit)
    steer_target = np.clip(steer_command, -steering.angle_max, steering.angle_max)
    sums = [np.zeros_like(target) for _ in range(5)]
    for _ in range(n_substeps):
        load = normal_loads(vehicle, geometry, state.ax, state.ay)
        _, speed, slip_angle, steer = wheel_kinematics(state.vx, state.vy, state.yaw_rate, state.steer, geometry)
        slip, dslip = slip_ratio_and_slope(state.wheel_speed, np.maximum(speed, SPEED_FLOOR))
        fx, fy = tire_forces(model, slip, slip_angle, tire)
        stiffness = load * longitudinal_slope(model, slip, slip_angle, tire) * dslip
        state.motor_torque, torque_mean = lagged_torque(state.motor_torque, target, lag, lag_mean)
        force_y = load * fy
        # The implicit update's linearised F_x is capped where the friction circle leaves
        # room beside F_y, so the applied force never leaves the circle.
        grip_x = np.sqrt(np.maximum((tire.mu_max * load) ** 2 - force_y**2, 0.0))
        change, force_x = implicit_wheel_change(
            torque_mean / vehicle.wheel_radius, load * fx, stiffness, geometry.wheel_mass, dt, grip_x
        )
        state.wheel_speed = np.maximum(state.wheel_speed + change, 0.0)
        body_x, body_y = to_body_frame(steer, force_x, force_y)
        state.ax = (body_x.sum(axis=1) - smoothed_resistance(vehicle, state.vx)) / vehicle.mass
        state.ay = body_y.sum(axis=1) / vehicle.mass
        yaw_accel = yaw_moment(geometry, body_x, body_y) / vehicle.yaw_inertia
        state.vx = state.vx + dt * (state.ax + state.yaw_rate * state.vy)
        state.vy = state.vy + dt * (state.ay - state.yaw_rate * state.vx)
        state.yaw_rate = state.yaw_rate + dt * yaw_accel
        cos_h, sin_h = np.cos(state.heading), np.sin(state.heading)
        state.x = state.x + dt * (cos_h * state.vx - sin_h * state.vy)
        state.y = state.y + dt * (sin_h * state.vx + cos_h * state.vy)
        state.heading = state.heading + dt * state.yaw_rate
        steering.advance(state, steer_target, force_y[:, :2].sum(axis=1), dt)
        for total, value in zip(sums, (force_x / np.maximum(load, 1e-9), fy, load, slip, slip_angle)):
            total += value
    return PlanarRecord(*(total / n_substeps for total in sums))


def _cornering_residual(
    model: str, vehicle: VehicleParams, geometry: PlanarGeometry, tire: TireParams, state: PlanarState
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lateral, yaw) acceleration residuals of free-rolling wheels (λ = 0) in a steady turn
    (v̇_y = 0: a_y = r v_x; ṙ = 0), and the longitudinal specific force a_x."""
    load = normal_loads(vehicle, geometry, state.ax, state.ay)
    _, _, slip_angle, steer = wheel_kinematics(state.vx, state.vy, state.yaw_rate, state.steer, geometry)
    fx, fy = tire_forces(model, np.zeros_like(slip_angle), slip_angle, tire)
    body_x, body_y = to_body_frame(steer, load * fx, load * fy)
    lateral = body_y.sum(axis=1) / vehicle.mass - state.yaw_rate * state.vx
    yaw = yaw_moment(geometry, body_x, body_y) / vehicle.yaw_inertia
    return lateral, yaw, (body_x.sum(axis=1) - smoothed_resistance(vehicle, state.vx)) / vehicle.mass


def steady_cornering(
    model: str,
    vehicle: VehicleParams,
    geometry: PlanarGeometry,
    tire: TireParams,
    speed: np.ndarray,
    curvature: np.ndarray,
    iterations: int = 50,
) -> PlanarState:
    """The car in a steady turn of `curvature` (N,) [1/m] at CG speed `speed` (N,), wheels
    rolling freely, at the origin with its velocity along +x (heading = −sideslip).

    Newton's method on (v_y, δ) with a finite-difference Jacobian and limited steps, until
    both residuals are below RESIDUAL_TOLERANCE (about 5 iterations): the lateral force balance m a_y = m r v_x
    and zero yaw moment at r = V κ, loads from the steady accelerations. The
    turn must lie inside the tires' lateral limit (the environments check it). Driving
    resistance and the front wheels' steered drag are not balanced: the car starts to slow
    unless the controller drives it. ValueError if a row does not converge (a turn beyond the
    tires' lateral limit or the steering's reach).
    """
    speed = np.asarray(speed, dtype=np.float64)
    state = PlanarState.rolling(speed.shape[0], speed)
    state.yaw_rate = speed * curvature
    vy = state.yaw_rate * vehicle.l_rear  # zero rear slip: the kinematic start
    steer = vehicle.wheelbase * curvature
    step = 1e-6

    def residual(vy: np.ndarray, steer: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        state.vy, state.steer = vy, steer
        state.vx = np.sqrt(np.maximum(speed**2 - vy**2, 0.0))
        state.ax, state.ay = -state.yaw_rate * vy, state.yaw_rate * state.vx
        return _cornering_residual(model, vehicle, geometry, tire, state)

    for _ in range(iterations):
        f_lat, f_yaw, _ = residual(vy, steer)
        # Rows stop on their own convergence, so a row's start does not depend on its batch.
        active = (np.abs(f_lat) >= RESIDUAL_TOLERANCE) | (np.abs(f_yaw) >= RESIDUAL_TOLERANCE)
        if not active.any():
            break
        d_lat_v, d_yaw_v = (np.subtract(residual(vy + step, steer)[:2], (f_lat, f_yaw))) / step
        d_lat_s, d_yaw_s = (np.subtract(residual(vy, steer + step)[:2], (f_lat, f_yaw))) / step
        det = d_lat_v * d_yaw_s - d_lat_s * d_yaw_v
        det = np.where(np.abs(det) < 1e-12, 1e-12, det)
        # Steps limited to 0.02 rad and 5 % of the speed: a stiff tire (small λp0) saturates
        # within a few hundredths of a radian, where a full Newton step overshoots.
        step_vy = np.clip((f_lat * d_yaw_s - f_yaw * d_lat_s) / det, -0.05 * speed, 0.05 * speed)
        step_steer = np.clip((d_lat_v * f_yaw - d_yaw_v * f_lat) / det, -0.02, 0.02)
        new_vy = np.clip(vy - step_vy, -0.5 * speed, 0.5 * speed)
        new_steer = np.clip(steer - step_steer, -0.5, 0.5)
        vy, steer = np.where(active, new_vy, vy), np.where(active, new_steer, steer)
    f_lat, f_yaw, ax = residual(vy, steer)
    if np.any(np.abs(f_lat) >= RESIDUAL_TOLERANCE) or np.any(np.abs(f_yaw) >= RESIDUAL_TOLERANCE):
        raise ValueError(
            f"steady_cornering: no steady turn within {iterations} iterations for speed {speed}, curvature {curvature}"
        )
    state.ax = ax
    _, contact_speed, _, _ = wheel_kinematics(state.vx, state.vy, state.yaw_rate, state.steer, geometry)
    state.wheel_speed = contact_speed
    state.heading = -np.arctan2(state.vy, state.vx)
    state.steer_reference = state.steer.copy()
    return state


def single_track_yaw_gain(vehicle: VehicleParams, front_stiffness: float, rear_stiffness: float, speed: float) -> float:
    """Steady-state yaw-rate gain r/δ of the linear single-track model [1/s]:
    V/(L + K_us V²), K_us = m (l_r C_r − l_f C_f)/(L C_f C_r), axle cornering stiffnesses C [N/rad]."""
    length = vehicle.wheelbase
    understeer = (
        vehicle.mass
        * (vehicle.l_rear * rear_stiffness - vehicle.l_front * front_stiffness)
        / (length * front_stiffness * rear_stiffness)
    )
    return speed / (length + understeer * speed**2)
