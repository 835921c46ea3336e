"""One driven, steered wheel on a flat-track tire rig (docs/design.md#tire-rig; Fuse-thesis chapter 5, Tab. 9).

The rig holds the wheel centre's ground speed V and the normal load N constant (the car's
inertia is large against the wheel's over one second) and lets the wheel spin and steer:

    (J/r²) dV_w/dt = T/r − N f_x(λ, α),   λ = (V_w − V)/max(|V_w|, |V|)      (eqs. 2-15, wheel)
    T: first-order lag τ towards the command, |T| ≤ T_max
    α: integrated from a steering-rate command, |dα/dt| ≤ rate_max, |α| ≤ α_max, or prescribed

(f_x, f_y) come from `combined_slip.tire_forces` (λ-Method, brush or combined Magic Formula).
The wheel and motor updates are `envs.core.tires.wheel`'s; the tire slope ∂f_x/∂λ that the
semi-implicit update needs is a central difference of the same force function, so every tire
model integrates with one scheme. The tire is steady-state (no relaxation length).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs.core.batch import BatchState, batch_field
from envs.core.tires.combined_slip import TireParams, longitudinal_slope, tire_forces
from envs.core.tires.curves import slip_ratio_and_slope
from envs.core.tires.wheel import implicit_wheel_change, lag_factors, lagged_torque


@dataclass(frozen=True)
class RigParams:
    """The wheel and its actuators.

    radius r [m], inertia J [kg m²] (FPEV2-Kanon front wheel, Tab. 2), torque_max [N m] and
    time_constant [s] of the rig's drive ([assumed]: a drive that can saturate the tire at
    the largest load and μmax, μmax N r ≈ 1.06 kN m, with the in-wheel motors' 5 ms lag),
    steer_rate_max [rad/s] and slip_angle_max [rad] of the steering actuator ([assumed]:
    an EPS-like 1 rad/s at the road wheel and the FPEV2-Kanon's ±0.35 rad range).
    """

    radius: float = 0.302
    inertia: float = 1.24
    torque_max: float = 1200.0
    time_constant: float = 0.005
    steer_rate_max: float = 1.0
    slip_angle_max: float = 0.35

    @property
    def wheel_mass(self) -> float:
        """J/r²: the wheel's inertia as a mass at the contact patch [kg]."""
        return self.inertia / self.radius**2


@dataclass
class RigState(BatchState):
    """Mutable batch state, (N,) arrays: rim speed V_w = r ω [m/s], motor torque [N m], slip angle [rad]."""

    wheel_speed: np.ndarray = batch_field()
    motor_torque: np.ndarray = batch_field()
    slip_angle: np.ndarray = batch_field()


@dataclass
class RigRecord:
    """One control step: the forces (as f = F/N) at the end of each substep, averaged, and the
    end state's slip ratio and slip angle."""

    fx: np.ndarray
    fy: np.ndarray
    slip: np.ndarray
    slip_angle: np.ndarray


def steering_path(
    slip_angle: np.ndarray, rate_command: np.ndarray, rig: RigParams, dt: float, n_substeps: int
) -> np.ndarray:
    """Slip angles at the end of each substep (N, n_substeps) under a steering-rate command
    in [−1, 1] × rate_max, clipped to ±slip_angle_max."""
    steps = np.arange(1, n_substeps + 1) * dt
    path = slip_angle[:, None] + (rate_command * rig.steer_rate_max)[:, None] * steps
    return np.clip(path, -rig.slip_angle_max, rig.slip_angle_max)


def rig_step(
    model: str,
    rig: RigParams,
    state: RigState,
    tire: TireParams,
    speed: np.ndarray,
    load: np.ndarray,
    torque_command: np.ndarray,
    slip_angle_path: np.ndarray,
    dt: float,
) -> RigRecord:
    """Advance the batch by slip_angle_path.shape[1] substeps of dt, in place.

    torque_command (N,) [N m] is held over the step; slip_angle_path (N, n_substeps) gives α at
    the end of each substep (`steering_path`, or a prescribed profile).
    """
    lag, lag_mean = lag_factors(dt, rig.time_constant)
    target = np.clip(torque_command, -rig.torque_max, rig.torque_max)
    grip = tire.mu_max * load
    sum_fx, sum_fy = np.zeros_like(speed), np.zeros_like(speed)
    n_substeps = slip_angle_path.shape[1]
    for k in range(n_substeps):
        slip, dslip = slip_ratio_and_slope(state.wheel_speed, speed)
        fx, fy = tire_forces(model, slip, state.slip_angle, tire)
        if k:  # the forces at the end of the previous substep
            sum_fx += fx
            sum_fy += fy
        stiffness = load * longitudinal_slope(model, slip, state.slip_angle, tire) * dslip
        state.motor_torque, torque_mean = lagged_torque(state.motor_torque, target, lag, lag_mean)
        change, _ = implicit_wheel_change(torque_mean / rig.radius, load * fx, stiffness, rig.wheel_mass, dt, grip)
        state.wheel_speed = state.wheel_speed + change
        state.slip_angle = slip_angle_path[:, k]
    end_slip, _ = slip_ratio_and_slope(state.wheel_speed, speed)
    fx, fy = tire_forces(model, end_slip, state.slip_angle, tire)
    return RigRecord((sum_fx + fx) / n_substeps, (sum_fy + fy) / n_substeps, end_slip, state.slip_angle.copy())
