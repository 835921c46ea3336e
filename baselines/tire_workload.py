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
wheel, unlike the car's SRC); the step is the core's `src_torque`. ω_n = 60 rad/s stays well below the 200 rad/s motor lag and the
500 Hz control rate.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from envs.core.control.extremum_seeking import DitherSettings, ExtremumSeeking
from envs.core.control.slip_control import (
    RIG_SRC_NATURAL_FREQUENCY,
    RIG_STEER_GAIN,
    pole_placement_gains,
    src_loop_response,
    tire_rig_command,
)
from envs.core.tires.combined_slip import lambda_method_slip_for_angle, optimal_slip_pair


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
        natural_frequency: float = RIG_SRC_NATURAL_FREQUENCY,
        damping: float = 1.0,
        steer_gain: float = RIG_STEER_GAIN,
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
        rig = self.rig
        command, self.integral = tire_rig_command(
            measured,
            slip_target,
            alpha_target if self.steered else None,
            self.integral,
            (self.kp, self.ki),
            self.steer_gain,
            self.dt,
            rig.torque_max,
            rig.steer_rate_max,
        )
        return command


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


class ExtremumSeekingPair(LambdaMethod):
    """Extremum seeking of the slip pair (Ariyur-Krstić-2003, ch. 1): searches the (λ*, α*) that maximise
    the measured force component along θ online, without a tire model, and tracks it with the
    λ-Method's SRC and steering loop.

    From `start_time` on, each row starts at the λ-Method's pair (eqs. 5-1..5-9) and runs the
    perturbation scheme of `envs.core.control.extremum_seeking`: (λ*, α*) = (λ̂, α̂) + (a_λ sin ω_λ t,
    a_α sin ω_α t), the washed-out objective demodulated against each dither (phase φ) and integrated.
    The objective J is the measured force component along θ: the documented `info["reward_force"]`
    (F·e_θ over μmax N, what a rig's hub load cell reads, scaled); the scheme climbs ln J, so the
    scale μmax N plays no part. Before `start_time`, and while J is not yet measured (the first step),
    it is the λ-Method; in the `slip_angle` task (α prescribed by the corner) it is the λ-Method throughout.

    Design point: the `default` scenario (1 s episodes at 500 Hz, metrics after 0.3 s): the dithers
    must be well inside the loops' bandwidths (SRC 60 rad/s, steering 30 1/s) yet several periods per
    tenth of a second, so the search settles within the scored window.

    Args:
        env, lambda_p0, natural_frequency, damping, steer_gain: as `LambdaMethod`.
        start_time: when the search starts [s] (the loops have reached the λ-Method pair).
        amplitude: dither amplitudes (a_λ, a_α) of the targets [–, rad].
        frequency: dither frequencies (f_λ, f_α) [Hz]: distinct, no low-order beat between them.
        gain: integrator gains (k_λ, k_α) [1/s per unit of η/J̄].
        phase: demodulation phases (φ_λ, φ_α) [rad]; default the nominal loops' lags at f: the SRC's
            closed loop (2ζω_n s + ω_n²)/(s² + 2ζω_n s + ω_n²) and the steering loop g/(s + g).
        washout_frequency: corner of the washout [Hz].
    """

    name = "extremum_seeking"

    def __init__(
        self,
        env: Any,
        lambda_p0: float | None = None,
        natural_frequency: float = RIG_SRC_NATURAL_FREQUENCY,
        damping: float = 1.0,
        steer_gain: float = RIG_STEER_GAIN,
        start_time: float = 0.15,
        amplitude: tuple[float, float] = (0.007, 0.007),
        frequency: tuple[float, float] = (15.0, 10.0),
        gain: tuple[float, float] = (80.0, 80.0),
        phase: tuple[float, float] | None = None,
        washout_frequency: float = 3.0,
    ):
        super().__init__(env, lambda_p0, natural_frequency, damping, steer_gain)
        if phase is None:
            phase = nominal_loop_phases(frequency, natural_frequency, damping, steer_gain)
        settings = DitherSettings(amplitude, frequency, phase, gain, washout_frequency)
        bounds = (np.array([-0.9, 0.0]), np.array([0.9, self.rig.slip_angle_max]))
        self.search = ExtremumSeeking(settings, self.dt, *bounds)
        self.start_steps = int(round(start_time / self.dt))
        self.steps = np.zeros(0, dtype=np.int64)

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        super().reset(num_envs, seed)
        self.search.reset(num_envs)
        self.steps = np.zeros(num_envs, dtype=np.int64)

    def episode_done(self, done: np.ndarray) -> None:
        super().episode_done(done)
        self.search.clear(done)
        self.steps[done] = 0

    def targets(self, measured: dict[str, np.ndarray], info: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
        slip, alpha = super().targets(measured, info)
        if not self.steered:
            return slip, alpha
        time = self.steps * self.dt
        starting = (self.steps >= self.start_steps) & ~self.search.started
        self.search.start(starting, np.stack([slip, alpha], axis=1)[starting])
        measured_force = info.get("reward_force")
        n = slip.shape[0]
        if measured_force is None:  # the reset step: nothing measured yet
            objective, valid = np.zeros(n), np.zeros(n, dtype=bool)
        else:
            objective = np.asarray(measured_force, dtype=float).reshape(n)
            valid = np.asarray(info.get("_reward_force", np.ones(n, dtype=bool))).reshape(n)
        active = self.search.started & valid & ~starting
        estimate = self.search.step(objective, time, active) + self.search.dither(time)
        self.steps += 1
        started = self.search.started
        return np.where(started, estimate[:, 0], slip), np.where(started, estimate[:, 1], alpha)


def nominal_loop_phases(
    frequency: tuple[float, float], natural_frequency: float, damping: float, steer_gain: float
) -> tuple[float, float]:
    """Phase lags (φ_λ, φ_α) [rad] of the nominal SRC (`src_loop_response`) and steering closed loops at the dither
    frequencies."""
    src = src_loop_response(natural_frequency, damping, frequency[0])
    s_angle = 2j * np.pi * frequency[1]
    steering = steer_gain / (s_angle + steer_gain)
    return float(-np.angle(src)), float(-np.angle(steering))
