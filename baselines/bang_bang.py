"""Bang-bang minimum-time control for chassis/MinimumTime-v0 (Fuse-thesis §4, docs/design.md#minimum-time).

The thesis' controller (eqs. 4-16..4-25): the minimum-time problem with |F_all| ≤ μmax(X) M g
has a bang-bang solution, full traction until the state meets the braking-limit curve
V_lim(X), then full braking. "Full" force is realised by slip ratio control at +λp0 (traction)
and −λp0 (braking), λp0 the tires' nominal peak slip, with the SRC of
`envs.core.control.slip_control`. V_lim(X) is integrated backwards from (Xf, Vf) with full braking on
the *prior* map (`envs.core.limits.minimum_time.braking_limit_curve`): with the estimated map this
is the thesis' full method, with a uniform μ = 0.5 map its "without estimation" case.

Slip-switch transient allowance (eqs. 4-27, 4-28; [recovered form], the scans give only the
idea): the tire force does not reverse at the instant of the switch. The motor torque lags
by τ_m, and the wheel must swing from V/(1 − λp0) to V(1 − λp0) ≈ 2λp0 V at the motor's full
torque; the force passes zero half-way. Treating that as a delay τ, the car keeps its traction
for τ after the command, so the switch is commanded when the state predicted τ ahead under the
measured acceleration a meets the curve:

    V + a τ ≥ V_lim(X + V τ + ½ a τ²),   τ = τ_m + λp0 V J_w / (r T_max)

(13 ms at the Tab. 7 switch, 6.4 m/s; 20 ms at the Tab. 6 switch, 11 m/s).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from envs.core.control.slip_control import pi_torque, src_gains
from envs.core.limits.minimum_time import braking_limit_curve
from envs.core.roads.surfaces import road_from_segments
from envs.core.tires.curves import wheel_speed_for_slip

#: Points of the braking-limit curve per episode (1 cm spacing on a 40 m track).
CURVE_POINTS = 4001


class BangBang:
    """Bang-bang SRC at ±λp0 switching on V_lim(X) of the prior map in `info`.

    Args:
        env: the (vector) env: reads the car's public data, λp0, the control period and the
            observation layout (measurements decoded by name).
        slip_target: λp0 of the SRC; default the env's `lambda_p0` (0.16, Tab. 4).
        natural_frequency, damping: the SRC's double pole (15 rad/s, ζ = 1).
        switch_delay: a fixed τ of the transient allowance [s]; default the speed-dependent
            τ_m + λp0 V J_w/(r T_max) above; 0 switches on the curve (no allowance).
    """

    name = "bang_bang"
    privileged = False
    listed = False  # the env's own prior; the scoreboard lists the named variants below
    env_overrides: dict[str, Any] = {}

    def __init__(
        self,
        env: Any,
        slip_target: float | None = None,
        natural_frequency: float = 15.0,
        damping: float = 1.0,
        switch_delay: float | None = None,
    ):
        vehicle = env.car
        self.car = vehicle
        self.dt = env.dt
        self.observation = env.observation_layout
        self.driven = vehicle.driven_axles
        self.n_axles = len(self.driven)
        self.lambda_p0 = env.config["lambda_p0"] or vehicle.lambda_p0
        self.slip_target = float(self.lambda_p0 if slip_target is None else slip_target)
        if not 0.0 < self.slip_target < 0.9:
            raise ValueError(f"slip_target={slip_target!r} is invalid: expected a slip ratio in (0, 0.9)")
        self.kp, self.ki = src_gains(
            vehicle, self.driven, self.slip_target, natural_frequency, damping, 2 * self.n_axles
        )
        self.torque_max = np.asarray(vehicle.motor_torque_max)[self.driven]
        if switch_delay is not None and not switch_delay >= 0:
            raise ValueError(f"switch_delay={switch_delay!r} must be >= 0")
        self.switch_delay = switch_delay
        wheel_inertia = np.asarray(vehicle.wheel_inertia)[self.driven]
        # Half-swing time per m/s of speed, of the slowest driven wheel.
        self.swing_per_speed = float(
            np.max(self.slip_target * wheel_inertia / (vehicle.wheel_radius * self.torque_max))
        )
        self.motor_lag = vehicle.motor_time_constant
        self.reset(0)

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.integral = np.zeros((num_envs, self.n_axles))
        self.braking = np.zeros(num_envs, dtype=bool)
        self.replan = np.ones(num_envs, dtype=bool)
        self.v_limit = np.zeros((num_envs, CURVE_POINTS))
        self.spacing = np.ones(num_envs)
        self.x_final = np.zeros(num_envs)

    def episode_done(self, done: np.ndarray) -> None:
        self.integral[done] = 0.0
        self.braking[done] = False
        self.replan[done] = True

    def _plan(self, rows: np.ndarray, info: dict[str, Any]) -> None:
        """V_lim(X) on the prior map for rows starting a new episode."""
        prior = road_from_segments(
            np.asarray(info["prior_map"])[rows], np.asarray(info["prior_mu_default"])[rows], self.lambda_p0
        )
        x_final = np.asarray(info["x_final"], dtype=np.float64)[rows]
        v_final = np.asarray(info["v_final_target"], dtype=np.float64)[rows]
        _, self.v_limit[rows] = braking_limit_curve(
            prior, self.car, np.zeros(rows.size), x_final, v_final, CURVE_POINTS
        )
        self.spacing[rows] = x_final / (CURVE_POINTS - 1)
        self.x_final[rows] = x_final
        self.replan[rows] = False

    def _limit_at(self, position: np.ndarray) -> np.ndarray:
        """V_lim at each row's position (linear interpolation on its grid; 0 past the line)."""
        k = np.clip(position / self.spacing, 0.0, CURVE_POINTS - 1.0)
        low = np.minimum(k.astype(np.int64), CURVE_POINTS - 2)
        rows = np.arange(position.size)
        w = k - low
        value = (1.0 - w) * self.v_limit[rows, low] + w * self.v_limit[rows, low + 1]
        return np.where(position > self.x_final, 0.0, value)

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        if self.replan.any():
            self._plan(np.flatnonzero(self.replan), info)
        measured = self.observation.decode(obs)
        speed, wheel, accel = measured["speed"], measured["wheel_speed"], measured["accel"]
        position = self.x_final - measured["distance_to_go"]
        tau = self.motor_lag + self.swing_per_speed * speed if self.switch_delay is None else self.switch_delay
        # Transient allowance (eqs. 4-27, 4-28): test the state τ ahead.
        ahead_speed = speed + accel * tau
        ahead_position = position + speed * tau + 0.5 * accel * tau * tau
        switch = ~self.braking & (ahead_speed >= self._limit_at(ahead_position))
        self.integral[switch] = 0.0  # the traction integrator says nothing about braking
        self.braking |= switch
        slip = np.where(self.braking, -self.slip_target, self.slip_target)[:, None]
        error = wheel_speed_for_slip(speed[:, None], slip) - wheel
        torque, self.integral = pi_torque(error, self.integral, self.kp, self.ki, self.dt, self.torque_max)
        return torque / self.torque_max


class BangBangEstimated(BangBang):
    """The thesis' full two-phase method: an estimation run maps μmax(X) (docs/design.md#friction-estimation), then
    the bang-bang maneuver switches on that map. Runs the env with prior_map="estimated"."""

    name = "bang_bang_estimated"
    listed = True
    env_overrides = {"prior_map": "estimated"}


class BangBangUniform(BangBang):
    """The thesis' "without estimation" case: bang-bang on a uniform μmax = 0.5 guess."""

    name = "bang_bang_uniform"
    listed = True
    env_overrides = {"prior_map": "uniform", "prior_mu": 0.5}


class BangBangTrueMap(BangBang):
    """Bang-bang on the true map. Privileged: no real car knows the road exactly; it isolates
    the cost of the SRC's transients from the cost of a wrong map."""

    name = "bang_bang_true_map"
    privileged = True
    listed = True
    env_overrides = {"prior_map": "true"}
