"""Tire workload baselines for chassis/TireWorkload-v0 (Fuse-thesis §5.1, docs/design.md#combined-slip).

`lambda_method`: the thesis' optimal slip pair for the wanted force direction θ (eqs.
5-1..5-9, `envs.core.tires.combined_slip.optimal_slip_pair`), or for the corner's slip angle its
variable slip ratio (`lambda_method_slip_for_angle`), tracked by the slip ratio control
(SRC, Fig. 18: PI on the wheel speed towards V_w* = V/(1 − λ*) or V(1 + λ*)) and a
proportional steering loop on α. `fixed_slip`: the conventional method, λ* = ±λp0 whatever
the slip angle, with the λ-Method's steering. `optimal_pair` (privileged oracle): the same
loops tracking the tire model's numerically optimal (λ, α) from `info`.

SRC gains: a double pole at ω_n on the wheel's own inertia, K_p = 2ζω_n J/r, K_i = ω_n² J/r
(`envs.core.control.slip_control.pole_placement_gains`; on the rig no car mass is reflected into the
wheel, unlike the car's SRC). ω_n = 60 rad/s stays well below the 200 rad/s motor lag and the
500 Hz control rate.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from envs.core.control.slip_control import pi_torque, pole_placement_gains
from envs.core.tires.combined_slip import lambda_method_slip_for_angle, optimal_slip_pair
from envs.core.tires.curves import wheel_speed_for_slip


class LambdaMethod:
    """The λ-Method (eqs. 5-1..5-9) with SRC and a steering loop.

    Args:
        env: the (vector) env: reads the rig's public data (radius, inertia, torque and
            steering limits), the task and the control period.
        lambda_p0: the tire's nominal peak slip; default the env's `lambda_p0` (the middle of
            its range if it is randomised: the true value is not observed).
        natural_frequency, damping: the SRC's closed-loop double pole (60 rad/s, ζ = 1).
        steer_gain: α loop gain [1/s]: commanded rate = steer_gain·(α* − α) (30 1/s).
    """

    name = "lambda_method"
    privileged = False

    def __init__(
        self,
        env: Any,
        lambda_p0: float | None = None,
        natural_frequency: float = 60.0,
        damping: float = 1.0,
        steer_gain: float = 30.0,
    ):
        rig = env.rig
        self.rig = rig
        self.dt = env.dt
        self.observation = env.observation_layout
        self.steered = env.config["task"] == "direction"
        low, high = env.config["lambda_p0"]
        self.lambda_p0 = 0.5 * (low + high) if lambda_p0 is None else float(lambda_p0)
        if not 0.0 < self.lambda_p0 < 0.9:
            raise ValueError(f"lambda_p0={lambda_p0!r} is invalid: expected a slip ratio in (0, 0.9)")
        self.kp, self.ki = pole_placement_gains(np.float64(rig.inertia), rig.radius, natural_frequency, damping)
        self.steer_gain = steer_gain
        self.integral = np.zeros(0)

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.integral = np.zeros(num_envs)

    def episode_done(self, done: np.ndarray) -> None:
        self.integral[done] = 0.0

    def targets(self, measured: dict[str, np.ndarray], info: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
        """(λ*, α*) for the observed direction (or the corner's measured slip angle); `measured` is
        the decoded observation (`env.observation_layout.decode`)."""
        direction = measured["force_direction"]
        if self.steered:
            theta = np.arctan2(direction[:, 1], direction[:, 0])
            return optimal_slip_pair(theta, self.lambda_p0)
        alpha = measured["slip_angle"]
        return lambda_method_slip_for_angle(alpha, self.lambda_p0, direction[:, 0] < 0.0), alpha

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        measured = self.observation.decode(obs)
        slip_target, alpha_target = self.targets(measured, info)
        speed, wheel = measured["speed"], measured["wheel_speed"]
        error = wheel_speed_for_slip(speed, slip_target) - wheel
        torque, self.integral = pi_torque(error, self.integral, self.kp, self.ki, self.dt, self.rig.torque_max)
        if not self.steered:
            return (torque / self.rig.torque_max)[:, None]
        alpha = measured["slip_angle"]
        rate = np.clip(self.steer_gain * (alpha_target - alpha) / self.rig.steer_rate_max, -1.0, 1.0)
        return np.stack([torque / self.rig.torque_max, rate], axis=1)


class FixedSlip(LambdaMethod):
    """The conventional method: SRC at λ* = +λp0 when the wanted force points forward (cos θ >
    1e-6, or a traction corner) and −λp0 otherwise (a purely lateral θ = 90° brakes, as the
    λ-Method does beyond its coasting direction), whatever the slip angle; the steering is the
    λ-Method's α(θ)."""

    name = "fixed_slip"

    def targets(self, measured: dict[str, np.ndarray], info: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
        _, alpha_target = super().targets(measured, info)
        forward = measured["force_direction"][:, 0] > 1e-6
        return np.where(forward, self.lambda_p0, -self.lambda_p0), alpha_target


class OptimalPair(LambdaMethod):
    """The same SRC and steering loop tracking the tire model's numerically optimal (λ, α).

    Privileged: reads `info["oracle_slip_target"]` and `info["oracle_slip_angle_target"]`,
    computed from the true tire model and parameters. It shows how close the servo loops
    come to the physical limit when the target is right.
    """

    name = "optimal_pair"
    privileged = True

    def targets(self, measured: dict[str, np.ndarray], info: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
        n = measured["speed"].shape[0]
        slip, alpha = info["oracle_slip_target"], info["oracle_slip_angle_target"]
        return np.asarray(slip).reshape(n), np.asarray(alpha).reshape(n)
