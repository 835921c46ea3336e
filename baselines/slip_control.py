"""Traction baselines for chassis/Traction-v0: full throttle and slip ratio control (SRC).

SRC (Fuse-thesis Fig. 18, docs/design.md#slip-ratio-control): the wheel-speed reference V_w* = V/(1 − λ*) and a PI
controller per driven axle with a double closed-loop pole at ω_n (15 rad/s, the thesis'
simulations). The law and its pole-placement gains are `envs.core.control.slip_control` (shared with
the bang-bang baseline and the friction-estimation run).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from envs.core.control.slip_control import pi_torque, src_gains
from envs.core.tires.curves import wheel_speed_for_slip


class FullThrottle:
    """Every driven axle at +1 (full motor torque): the no-control reference."""

    name = "full_throttle"
    privileged = False

    def __init__(self, env: Any):
        self.n_axles = env.single_action_space.shape[0]

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.num_envs = num_envs

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        return np.ones((obs.shape[0], self.n_axles))

    def episode_done(self, done: np.ndarray) -> None:
        pass


class SlipRatioControl:
    """Batched SRC (Fuse-thesis Fig. 18): PI on wheel speed towards V_w* = V/(1 − λ*).

    Args:
        env: the (vector) env; reads the car's public data (mass, radius, wheel inertias,
            motor torque limits, drive layout) and the control period.
        slip_target: λ*; default the preset's nominal optimal slip `lambda_p0` (0.16 for the
            FPEV2-Kanon, Tab. 4/9). An array (N, 1) gives each sub-env its own λ*.
        natural_frequency: ω_n of the closed-loop double pole [rad/s] (15, thesis simulations;
            the E-Runner test used 2, Tab. 14).
        damping: ζ (1: double pole).
    """

    name = "src"
    privileged = False

    def __init__(
        self, env: Any, slip_target: float | None = None, natural_frequency: float = 15.0, damping: float = 1.0
    ):
        vehicle = env.car
        self.dt = env.dt
        self.observation = env.observation_layout
        self.driven = vehicle.driven_axles
        self.n_axles = len(self.driven)
        self.slip_target = np.asarray(vehicle.lambda_p0 if slip_target is None else slip_target, dtype=np.float64)
        if not np.all(np.abs(self.slip_target) < 0.9):
            raise ValueError(f"slip_target={slip_target!r} is invalid: expected slip ratios in (-0.9, 0.9)")
        self.torque_max = np.asarray(vehicle.motor_torque_max)[self.driven]
        self.kp, self.ki = src_gains(
            vehicle, self.driven, self.slip_target, natural_frequency, damping, 2 * self.n_axles
        )
        self.integral = np.zeros((0, self.n_axles))

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.integral = np.zeros((num_envs, self.n_axles))

    def episode_done(self, done: np.ndarray) -> None:
        self.integral[done] = 0.0

    def slip_reference(self, info: dict[str, Any]) -> np.ndarray | float:
        return self.slip_target

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        measured = self.observation.decode(obs)
        speed, wheel = measured["speed"][:, None], measured["wheel_speed"]
        error = wheel_speed_for_slip(speed, self.slip_reference(info)) - wheel
        torque, self.integral = pi_torque(error, self.integral, self.kp, self.ki, self.dt, self.torque_max)
        return torque / self.torque_max


class SlipRatioControlOracle(SlipRatioControl):
    """SRC whose λ* is the true peak slip of the surface under each wheel.

    Privileged: reads `info["oracle_slip_peak"]`, which no real car has. It shows how close
    perfect knowledge of the road brings the SRC to the physical limit.
    """

    name = "src_oracle"
    privileged = True

    def slip_reference(self, info: dict[str, Any]) -> np.ndarray:
        return np.asarray(info["oracle_slip_peak"]).reshape(-1, self.n_axles)
