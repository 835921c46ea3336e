"""Cornering baselines for chassis/Cornering-v0 (Fuse-thesis chapters 5–6, docs/design.md#baselines).

Both share a path-following steering controller and a slip ratio control (SRC, Fig. 18) on
every wheel; they differ only in each wheel's slip target:

* `conventional`: a fixed slip ratio λ* = +λp0 (traction) or −λp0 (braking) on every wheel,
  whatever its slip angle. A tire that also carries lateral force then runs past its
  combined-slip peak (|λ| > λp0): it is over-saturated.
* `lambda_method`: each wheel's slip ratio from its own slip angle (the λ-Method's variable
  slip ratio, eqs. 5-2..5-9, `lambda_method_slip_for_angle`), so its combined slip is λp0
  and the tire works at its limit.

Steering (Stanley-type with curvature feedforward): δ* = L κ(s + d_ff) − k_ψ e_c
− atan(k_e e_f / V) + k_r (V κ − r), with e_c = e_ψ + atan(v_y/v_x) the course error (the
heading error plus the sideslip: the velocity's direction against the lane's), e_f = e_y +
l_f sin e_c the front axle's lateral offset, V the speed and r the yaw rate, all from the
observation.

SRC per wheel: V_w* = |V_i|/(1 − λ*) (driving) or |V_i|(1 + λ*) (braking) with |V_i| the
wheel's contact speed from the measured body velocities, yaw rate and steering angle (the
plant's own kinematics, `envs.core.vehicles.planar.wheel_kinematics`), PI with a double pole at ω_n
(15 rad/s, the thesis' simulations) on the wheel and its quarter of the car's mass
(`envs.core.control.slip_control.src_gains`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from envs.core.control.slip_control import pi_torque, src_gains
from envs.core.tires.combined_slip import lambda_method_slip_for_angle
from envs.core.tires.curves import wheel_speed_for_slip
from envs.core.vehicles.planar import PlanarGeometry, wheel_kinematics

#: Wheel → axle (FL, FR front; RL, RR rear).
AXLE_OF_WHEEL = np.array([0, 0, 1, 1])


class Conventional:
    """Fixed-slip SRC (λ* = ±λp0 on every wheel) with path-following steering.

    Args:
        env: the (vector) env; reads the car's public data, the observation layout, the
            steering range, the preview distances, the control period and the tire's nominal λp0.
        lambda_p0: the slip target's magnitude; default the env's `lambda_p0` (the tire's
            nominal peak slip, public data like the car's).
        natural_frequency, damping: the SRC's closed-loop double pole (15 rad/s, ζ = 1).
        lateral_gain: Stanley gain k_e [1/s] (10); heading_gain: k_ψ (3); yaw_rate_gain:
            k_r [s] (0.3); feedforward_distance: d_ff [m] ahead of the CG for the curvature
            feedforward (the front axle, l_f, by default). Tuned on the `traction` scenario
            for the tightest line (λ-Method within 0.13 m on every tire model).
    """

    name = "conventional"
    privileged = False

    def __init__(
        self,
        env: Any,
        lambda_p0: float | None = None,
        natural_frequency: float = 15.0,
        damping: float = 1.0,
        lateral_gain: float = 10.0,
        heading_gain: float = 3.0,
        yaw_rate_gain: float = 0.3,
        feedforward_distance: float | None = None,
    ):
        vehicle = env.car
        config = env.config
        self.car = vehicle
        self.geometry = PlanarGeometry.of(vehicle)
        self.dt = env.dt
        self.observation = env.observation_layout
        self.lambda_p0 = float(config["lambda_p0"] if lambda_p0 is None else lambda_p0)
        if not 0.0 < self.lambda_p0 < 0.9:
            raise ValueError(f"lambda_p0={lambda_p0!r} is invalid: expected a slip ratio in (0, 0.9)")
        self.kp, self.ki = src_gains(vehicle, AXLE_OF_WHEEL, self.lambda_p0, natural_frequency, damping, 4)
        self.gains = (lateral_gain, heading_gain, yaw_rate_gain)
        self.angle_max = config["steer_angle_max"]
        self.preview = np.asarray(config["preview_distances"])
        distance = vehicle.l_front if feedforward_distance is None else float(feedforward_distance)
        # Linear interpolation weights of a point among the preview points: the feedforward's
        # and the CG's (the lane curvature now, for the yaw-rate reference).
        self.feedforward_weights = self._weights(distance)
        self.current_weights = self._weights(0.0)
        self.integral = np.zeros((0, 4))

    def _weights(self, distance: float) -> np.ndarray:
        return np.array(
            [np.interp(distance, self.preview, np.eye(len(self.preview))[j]) for j in range(len(self.preview))]
        )

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.integral = np.zeros((num_envs, 4))

    def episode_done(self, done: np.ndarray) -> None:
        self.integral[done] = 0.0

    def slip_targets(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        """λ* per wheel (N, 4): ±λp0 everywhere (`signals`: the observation decoded by name)."""
        return np.repeat(signals["direction"][:, None] * self.lambda_p0, 4, axis=1)

    def steering(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        """Steering command δ* [rad] (N,)."""
        lateral_gain, heading_gain, yaw_rate_gain = self.gains
        vx, vy = signals["forward_velocity"], signals["lateral_velocity"]
        curvature = signals["curvature_preview"] @ self.feedforward_weights
        speed = np.maximum(np.hypot(vx, vy), 1.0)
        # The course (velocity direction) relative to the lane: heading error plus sideslip.
        error = signals["heading_error"] + np.arctan2(vy, np.maximum(vx, 0.1))
        front_offset = signals["lateral_offset"] + self.car.l_front * np.sin(error)
        feedback = -heading_gain * error - np.arctan(lateral_gain * front_offset / speed)
        yaw_rate_error = speed * (signals["curvature_preview"] @ self.current_weights) - signals["yaw_rate"]
        return self.car.wheelbase * curvature + feedback + yaw_rate_gain * yaw_rate_error

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        signals = self.observation.decode(obs)
        _, contact_speed, _, _ = wheel_kinematics(
            signals["forward_velocity"],
            signals["lateral_velocity"],
            signals["yaw_rate"],
            signals["steer"],
            self.geometry,
        )
        reference = wheel_speed_for_slip(contact_speed, self.slip_targets(signals))
        torque_max = np.maximum(self.geometry.torque_max, 1e-9)
        torque, self.integral = pi_torque(
            reference - signals["wheel_speed"], self.integral, self.kp, self.ki, self.dt, torque_max
        )
        steer = np.clip(self.steering(signals) / self.angle_max, -1.0, 1.0)
        return np.concatenate([torque / torque_max, steer[:, None]], axis=1)


class LambdaMethod(Conventional):
    """The λ-Method's variable slip ratio per wheel (eqs. 5-2..5-9): λ*_i from the wheel's
    measured slip angle α_i, traction λ = 1 − (cos α − r), braking λ = cos α − r − 1,
    r = sqrt(λp0² − sin² α), so every tire's combined slip is λp0; same steering and SRC as
    `conventional`."""

    name = "lambda_method"

    def slip_targets(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        braking = (signals["direction"] < 0)[:, None]
        return lambda_method_slip_for_angle(signals["slip_angle"], self.lambda_p0, braking)
