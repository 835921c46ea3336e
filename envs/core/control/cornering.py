"""The cornering controllers' shared inner loops (Cornering-v0's baselines and its `slip_target` action modes):
a path-following steering law and a slip ratio control (SRC) on every wheel, both from the measured signals the
observation shows (`ObservationLayout.decode`: names as in Cornering-v0's observation table).

Steering (Stanley-type with curvature feedforward): δ* = L κ(s + d_ff) − k_ψ e_c − atan(k_e e_f / V)
+ k_r (V κ − r), with e_c = e_ψ + atan(v_y/v_x) the course error (the heading error plus the sideslip: the
velocity's direction against the lane's), e_f = e_y + l_f sin e_c the front axle's lateral offset, V the speed and
r the yaw rate.

SRC per wheel: V_w* = |V_i|/(1 − λ*) (driving) or |V_i|(1 + λ*) (braking) with |V_i| the wheel's contact speed from
the measured body velocities, yaw rate and steering angle (the plant's own kinematics, `wheel_kinematics`), PI with
a double pole at ω_n on the wheel and its quarter of the car's mass (`src_gains`); the step is `src_torque`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs.core.control.slip_control import src_gains, src_torque
from envs.core.vehicles.planar import PlanarGeometry, wheel_kinematics
from envs.core.vehicles.presets import VehicleParams

Signals = dict[str, np.ndarray]

#: Wheel → axle (FL, FR front; RL, RR rear).
AXLE_OF_WHEEL = np.array([0, 0, 1, 1])


@dataclass(frozen=True)
class PathFollowerGains:
    """Gains of the path-following steering: k_e [1/s] on the front axle's offset, k_ψ on the course error,
    k_r [s] on the yaw-rate error. Tuned on Cornering-v0's `traction` scenario for the tightest line (λ-Method
    within 0.13 m on every tire model)."""

    lateral_gain: float = 10.0
    heading_gain: float = 3.0
    yaw_rate_gain: float = 0.3


def course_error(signals: Signals) -> np.ndarray:
    """e_c [rad] (N,): the course (velocity direction) relative to the lane, heading error plus sideslip."""
    vx, vy = signals["forward_velocity"], signals["lateral_velocity"]
    return signals["heading_error"] + np.arctan2(vy, np.maximum(vx, 0.1))


def preview_weights(distance: float, preview: np.ndarray) -> np.ndarray:
    """Linear interpolation weights (K,) of the lane curvature `distance` ahead among the preview points."""
    eye = np.eye(len(preview))
    return np.array([np.interp(distance, preview, eye[j]) for j in range(len(preview))])


@dataclass(frozen=True, eq=False)
class PathFollower:
    """The steering law for one car and preview: `feedforward_weights` pick κ at d_ff ahead of the CG,
    `current_weights` κ at the CG (the yaw-rate reference)."""

    car: VehicleParams
    feedforward_weights: np.ndarray
    current_weights: np.ndarray
    gains: PathFollowerGains = PathFollowerGains()

    @classmethod
    def of(
        cls,
        car: VehicleParams,
        preview: np.ndarray,
        gains: PathFollowerGains = PathFollowerGains(),
        feedforward_distance: float | None = None,
    ) -> PathFollower:
        """The follower with d_ff = `feedforward_distance` (default l_f, the front axle)."""
        distance = car.l_front if feedforward_distance is None else float(feedforward_distance)
        return cls(car, preview_weights(distance, preview), preview_weights(0.0, preview), gains)

    def steer(self, signals: Signals) -> np.ndarray:
        """Steering command δ* [rad] (N,), unclipped."""
        gains = self.gains
        vx, vy = signals["forward_velocity"], signals["lateral_velocity"]
        curvature = signals["curvature_preview"] @ self.feedforward_weights
        speed = np.maximum(np.hypot(vx, vy), 1.0)
        error = course_error(signals)
        front_offset = signals["lateral_offset"] + self.car.l_front * np.sin(error)
        feedback = -gains.heading_gain * error - np.arctan(gains.lateral_gain * front_offset / speed)
        yaw_rate_error = speed * (signals["curvature_preview"] @ self.current_weights) - signals["yaw_rate"]
        return self.car.wheelbase * curvature + feedback + gains.yaw_rate_gain * yaw_rate_error


@dataclass(frozen=True, eq=False)
class WheelSlipControl:
    """The SRC on all four wheels of one car: PI gains (4,) for a double pole at ω_n, ζ, at the nominal λp0."""

    geometry: PlanarGeometry
    kp: np.ndarray
    ki: np.ndarray
    dt: float

    @classmethod
    def of(
        cls, car: VehicleParams, lambda_p0: float, natural_frequency: float, damping: float, dt: float
    ) -> WheelSlipControl:
        """The loop for `car` at control period `dt`: gains for a double pole at `natural_frequency` [rad/s],
        damping ratio `damping`, on each wheel's adhesion inertia at slip `lambda_p0`."""
        kp, ki = src_gains(car, AXLE_OF_WHEEL, lambda_p0, natural_frequency, damping, 4)
        return cls(PlanarGeometry.of(car), kp, ki, dt)

    def torque(self, signals: Signals, slip_target: np.ndarray, integral: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(wheel torques / each motor's limit (N, 4), the PI's new integral) tracking λ* = `slip_target` (N, 4)
        on the measured contact and wheel speeds."""
        _, contact_speed, _, _ = wheel_kinematics(
            signals["forward_velocity"],
            signals["lateral_velocity"],
            signals["yaw_rate"],
            signals["steer"],
            self.geometry,
        )
        torque_max = np.maximum(self.geometry.torque_max, 1e-9)
        torque, integral = src_torque(
            contact_speed, signals["wheel_speed"], slip_target, integral, self.kp, self.ki, self.dt, torque_max
        )
        return torque / torque_max, integral
