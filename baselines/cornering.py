"""Cornering baselines for chassis/Cornering-v0 (Fuse-thesis chapters 5–6, docs/design.md#baselines).

All share a path-following steering controller and a slip ratio control (SRC, Fig. 18) on
every wheel; they differ only in each wheel's slip target:

* `conventional`: a fixed slip ratio λ* = +λp0 (traction) or −λp0 (braking) on every wheel,
  whatever its slip angle. A tire that also carries lateral force then runs past its
  combined-slip peak (|λ| > λp0): it is over-saturated.
* `lambda_method`: each wheel's slip ratio from its own slip angle (the λ-Method's variable
  slip ratio, eqs. 5-2..5-9, `lambda_method_slip_for_angle`), so its combined slip is λp0
  and the tire works at its limit.
* `lambda_method_dyc`: the λ-Method's targets shifted left/right by a direct yaw-moment control
  (Kamachi-Walters 2006; `LambdaMethodDYC`), the moment from a yaw-rate reference on the path.

Steering (Stanley-type with curvature feedforward, `envs.core.control.cornering.PathFollower`) and SRC per wheel
(`WheelSlipControl`: PI with a double pole at ω_n, 15 rad/s as in the thesis' simulations, on the measured contact
speeds) are the core's, shared with Cornering-v0's `slip_target` action modes; both read only the observation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from envs.core.constants import GRAVITY
from envs.core.control.cornering import (
    PathFollower,
    PathFollowerGains,
    WheelSlipControl,
    course_error,
    preview_weights,
)
from envs.core.tires.combined_slip import lambda_method_slip_for_angle
from envs.core.vehicles.planar import normal_loads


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
        lateral_gain: float = PathFollowerGains.lateral_gain,
        heading_gain: float = PathFollowerGains.heading_gain,
        yaw_rate_gain: float = PathFollowerGains.yaw_rate_gain,
        feedforward_distance: float | None = None,
    ):
        vehicle = env.car
        config = env.config
        self.car = vehicle
        self.dt = env.dt
        self.observation = env.observation_layout
        self.lambda_p0 = float(config["lambda_p0"] if lambda_p0 is None else lambda_p0)
        if not 0.0 < self.lambda_p0 < 0.9:
            raise ValueError(f"lambda_p0={lambda_p0!r} is invalid: expected a slip ratio in (0, 0.9)")
        self.slip_control = WheelSlipControl.of(vehicle, self.lambda_p0, natural_frequency, damping, self.dt)
        self.geometry = self.slip_control.geometry
        self.angle_max = config["steer_angle_max"]
        self.preview = np.asarray(config["preview_distances"])
        gains = PathFollowerGains(lateral_gain, heading_gain, yaw_rate_gain)
        self.path_follower = PathFollower.of(vehicle, self.preview, gains, feedforward_distance)
        self.current_weights = self.path_follower.current_weights  # κ at the CG
        self.integral = np.zeros((0, 4))

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.integral = np.zeros((num_envs, 4))

    def episode_done(self, done: np.ndarray) -> None:
        self.integral[done] = 0.0

    def slip_targets(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        """λ* per wheel (N, 4): ±λp0 everywhere (`signals`: the observation decoded by name)."""
        return np.repeat(signals["direction"][:, None] * self.lambda_p0, 4, axis=1)

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        return self.command(self.observation.decode(obs))

    def command(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        """The action (N, 5) from the decoded observation: SRC torques on λ*, steering."""
        torque, self.integral = self.slip_control.torque(signals, self.slip_targets(signals), self.integral)
        steer = np.clip(self.path_follower.steer(signals) / self.angle_max, -1.0, 1.0)
        return np.concatenate([torque, steer[:, None]], axis=1)


class LambdaMethod(Conventional):
    """The λ-Method's variable slip ratio per wheel (eqs. 5-2..5-9): λ*_i from the wheel's
    measured slip angle α_i, traction λ = 1 − (cos α − r), braking λ = cos α − r − 1,
    r = sqrt(λp0² − sin² α), so every tire's combined slip is λp0; same steering and SRC as
    `conventional`."""

    name = "lambda_method"

    def slip_targets(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        braking = (signals["direction"] < 0)[:, None]
        return lambda_method_slip_for_angle(signals["slip_angle"], self.lambda_p0, braking)


@dataclass(frozen=True)
class YawMomentControl:
    """Parameters of the direct yaw-moment control (`LambdaMethodDYC`), units in its docstring."""

    yaw_gain: float
    yaw_integral_gain: float
    feedforward_gain: float
    offset_gain: float
    course_gain: float
    slip_stiffness: float
    slip_shift_max: float
    braking_slip_shift_max: float


class LambdaMethodDYC(LambdaMethod):
    """The λ-Method plus direct yaw-moment control (DYC) by a left/right difference of the in-wheel
    motors' drive (Kamachi-Walters 2006): the car's yaw is controlled by the wheels, not only by the
    steering.

    Yaw-rate reference from the path (Kamachi-Walters' r* = V/R, the path's curvature κ from the
    observation's `curvature_preview` at the CG), corrected by the path errors so the yaw moment also
    pulls the car back onto the line: r* = V κ − k_y e_y − k_c e_c, e_y the lateral offset, e_c the
    course error (heading error plus sideslip). The yaw moment is a P (default) or PI law on the yaw-rate
    error with the reference's own yaw acceleration as feedforward (the yaw moment the path's change of
    curvature and speed needs, I_z ṙ*):

        M_z = k_ff I_z ṙ* + K_p (r* − r) + K_i ∫(r* − r) dt,   ṙ* = a_x κ + V² dκ/ds,

    dκ/ds from the first two preview points, a_x the measured acceleration. The moment is a torque
    difference ΔT = M_z r_w / d between the right and left wheels of each axle (track d, wheel radius
    r_w; shared over the driven axles), ΔF_x,i = ±ΔT/(2 r_w) per wheel, + on the right (a left-turning
    moment). It is realised through the slip control, not added after it: each wheel's slip target is
    shifted by the slip that carries its ΔF_x,i, Δλ_i = ΔF_x,i / (C_λ N̂_i), with N̂_i the wheel's load
    from the measured accelerations (`envs.core.vehicles.planar.normal_loads`) and C_λ a nominal secant
    slip stiffness per unit load, clipped to ±Δλ_max; the λ-Method's target λ*_i (eqs. 5-2..5-9) becomes
    λ*_i + Δλ_i. A torque added after the SRC's PI would be cancelled by the PI's integrator within
    about 1/ω_n (the wheel-speed error it causes is what the integrator removes) and the two integrators
    would then fight; measured in `traction` it leaves the λ-Method's line unchanged (P) or costs a
    third of its limit ratio (PI).

    Design point: the `traction` scenario (R 15 m, μmax 0.35, V_e 6 m/s), K_p, k_y, k_c and Δλ_max
    tuned there on all three tire models; a left-turning moment slows the inner (left) wheels. In
    braking every wheel already sits at the peak of its combined slip and the λ-Method's line is
    within 0.03 m: a symmetric shift of the targets only costs braking force (limit ratio 0.80–0.84
    at Δλ_max 0.2, 0.984–0.987 at 0.02 against 0.988–0.990, lateral error not lower), so by default
    DYC is off in braking (`braking_slip_shift_max` 0) and the controller brakes as `lambda_method`.

    Args:
        yaw_gain: K_p [N m per rad/s] (60 000: the shift saturates at about 0.035 rad/s of error).
        yaw_integral_gain: K_i [N m per rad] (0: a P law; the PI's integral is held within the moment
            that saturates the shift at the static loads).
        feedforward_gain: k_ff on I_z ṙ* (1).
        offset_gain: k_y [1/(m s)] (2.5); course_gain: k_c [1/s] (10). Both 0 give the pure r* = V κ:
            in `traction` it holds the yaw rate, the rear no longer drifts, the car gains traction it has
            no grip left to turn with and runs wide (0.26–0.43 m, off the path, at the default K_p;
            0.11–0.22 m at K_p 3 000, against the λ-Method's 0.07–0.12 m).
        slip_stiffness: C_λ, nominal ∂f_x/∂λ per unit load (2.0 ≈ μ/λp0 for μ ≈ 0.3; a design value, not
            the episode's μ).
        slip_shift_max: Δλ_max when driving (0.2); braking_slip_shift_max: Δλ_max when braking (0).
        lambda_p0, natural_frequency, damping, lateral_gain, heading_gain, yaw_rate_gain, feedforward_distance:
            `Conventional`'s (the same defaults).
    """

    name = "lambda_method_dyc"

    def __init__(
        self,
        env: Any,
        yaw_gain: float = 60_000.0,
        yaw_integral_gain: float = 0.0,
        feedforward_gain: float = 1.0,
        offset_gain: float = 2.5,
        course_gain: float = 10.0,
        slip_stiffness: float = 2.0,
        slip_shift_max: float = 0.2,
        braking_slip_shift_max: float = 0.0,
        lambda_p0: float | None = None,
        natural_frequency: float = 15.0,
        damping: float = 1.0,
        lateral_gain: float = PathFollowerGains.lateral_gain,
        heading_gain: float = PathFollowerGains.heading_gain,
        yaw_rate_gain: float = PathFollowerGains.yaw_rate_gain,
        feedforward_distance: float | None = None,
    ):
        super().__init__(
            env,
            lambda_p0,
            natural_frequency,
            damping,
            lateral_gain,
            heading_gain,
            yaw_rate_gain,
            feedforward_distance,
        )
        if slip_stiffness <= 0 or min(yaw_gain, yaw_integral_gain, slip_shift_max, braking_slip_shift_max) < 0:
            raise ValueError("LambdaMethodDYC: gains and slip shifts must be >= 0, slip_stiffness > 0")
        self.dyc = YawMomentControl(
            yaw_gain,
            yaw_integral_gain,
            feedforward_gain,
            offset_gain,
            course_gain,
            slip_stiffness,
            slip_shift_max,
            braking_slip_shift_max,
        )
        vehicle = self.car
        self.track_width = 0.5 * (vehicle.track_front + vehicle.track_rear)
        driven = self.geometry.torque_max > 0
        # ΔF_x per wheel per unit M_z: + right, − left, shared over the driven axles, 0 where undriven.
        self.moment_arm = np.where(driven, -np.sign(self.geometry.wheel_y), 0.0) / (
            self.track_width * max(int(driven.sum()) // 2, 1)
        )
        self.load_floor = 0.1 * vehicle.mass * GRAVITY / 4
        static_load = vehicle.mass * GRAVITY / 4
        self.integral_max = self.track_width * 2 * static_load * slip_stiffness * max(slip_shift_max, 1e-9)
        distance = self.preview[1] - self.preview[0] if len(self.preview) > 1 else 1.0
        self.slope_weights = (
            (preview_weights(float(self.preview[1]), self.preview) - self.current_weights) / distance
            if len(self.preview) > 1
            else np.zeros(len(self.preview))
        )
        self.yaw_integral = np.zeros(0)

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        super().reset(num_envs, seed)
        self.yaw_integral = np.zeros(num_envs)

    def episode_done(self, done: np.ndarray) -> None:
        super().episode_done(done)
        self.yaw_integral[done] = 0.0

    def yaw_rate_error(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        """r* − r [rad/s] (N,), r* = V κ − k_y e_y − k_c e_c."""
        speed = np.hypot(signals["forward_velocity"], signals["lateral_velocity"])
        curvature = signals["curvature_preview"] @ self.current_weights
        correction = self.dyc.offset_gain * signals["lateral_offset"] + self.dyc.course_gain * course_error(signals)
        return speed * curvature - correction - signals["yaw_rate"]

    def yaw_moment(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        """M_z [N m] (N,): feedforward I_z ṙ* plus the P(I) law on the yaw-rate error."""
        speed = np.hypot(signals["forward_velocity"], signals["lateral_velocity"])
        curvature = signals["curvature_preview"] @ self.current_weights
        reference_rate = signals["long_accel"] * curvature + speed**2 * (
            signals["curvature_preview"] @ self.slope_weights
        )
        feedback = self.dyc.yaw_gain * self.yaw_rate_error(signals) + self.dyc.yaw_integral_gain * self.yaw_integral
        return self.dyc.feedforward_gain * self.car.yaw_inertia * reference_rate + feedback

    def slip_shift(self, signals: dict[str, np.ndarray], moment: np.ndarray) -> np.ndarray:
        """Δλ (N, 4) that carries ΔF_x,i = ±(ΔT/2)/r_w, ΔT = M_z r_w/d, at the measured wheel loads."""
        force = moment[:, None] * self.moment_arm
        load = normal_loads(self.car, self.geometry, signals["long_accel"], signals["lat_accel"])
        shift_max = np.where(signals["direction"] < 0, self.dyc.braking_slip_shift_max, self.dyc.slip_shift_max)
        shift = force / (self.dyc.slip_stiffness * np.maximum(load, self.load_floor))
        return np.clip(shift, -shift_max[:, None], shift_max[:, None])

    def slip_targets(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        """The λ-Method's λ*_i plus the yaw moment's Δλ_i (N, 4)."""
        return super().slip_targets(signals) + self.slip_shift(signals, self.yaw_moment(signals))

    def command(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        action = super().command(signals)
        if self.dyc.yaw_integral_gain > 0:
            bound = self.integral_max / self.dyc.yaw_integral_gain
            self.yaw_integral = np.clip(self.yaw_integral + self.yaw_rate_error(signals) * self.dt, -bound, bound)
        return action
