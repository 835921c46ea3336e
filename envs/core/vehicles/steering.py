"""The EPS steering actuator of the planar vehicle (Cornering-v0; FPEV2-Kanon Tab. 3: ±0.35 rad).

Both actuators follow a reference δ_ref that moves towards the commanded angle at most at
`rate_max` and stays within ±`angle_max`; they differ in how the road-wheel angle δ follows it:

- `SteeringParams` (ideal): δ = δ_ref.
- `SteeringColumn`: a 1-DOF column referred to the road-wheel angle with stick-slip friction
  from the friction library (LuGre, `envs.core.plants.friction`, docs/design.md#stick-slip-friction),
      J δ̈ = τ − F_LuGre(δ̇) − t_p F_y,front,
  the tires' aligning moment through the pneumatic trail t_p, and the EPS motor torque τ
  (|τ| ≤ torque_max) from the ECU's position servo at the physics rate: Jeon-2000's adaptive
  friction compensation or its PID (`envs.core.control.friction_compensation`), tracking δ_ref with
  the reference rate as ė's feed-forward. At ±angle_max the column stops. Every column value
  here is [assumed]: the thesis gives only the range.

The column's and servo's states are batched (N,) arrays: δ, δ̇, the bristle state z and δ_ref
live in the car's state (`SteeringState`: `planar.PlanarState`); the servo law's integrator
or estimates in the law.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from envs.core.control.friction_compensation import AdaptiveGains, AdaptiveLaw, PIDLaw
from envs.core.plants.friction import LuGreParams, PlantState, lugre_step

SERVOS = ("pid", "adaptive")


class SteeringState(Protocol):
    """The steering fields of a car's batch state, (N,) arrays the actuators update in place:
    road-wheel angle δ, its rate δ̇, the LuGre bristle state z and the reference δ_ref."""

    steer: np.ndarray
    steer_rate: np.ndarray
    steer_bristle: np.ndarray
    steer_reference: np.ndarray


@dataclass(frozen=True)
class SteeringParams:
    """Ideal EPS: steering angle range ±angle_max [rad] and rate limit [rad/s] [assumed rate:
    the scan's unreadable second limit, read as a rate]."""

    angle_max: float = 0.35
    rate_max: float = 1.0

    def reference_step(self, state: SteeringState, target: np.ndarray, dt: float) -> np.ndarray:
        """Move δ_ref towards the (range-clipped) target by at most rate_max·dt; its rate."""
        change = np.clip(target - state.steer_reference, -self.rate_max * dt, self.rate_max * dt)
        state.steer_reference = state.steer_reference + change
        return change / dt

    def advance(self, state: SteeringState, target: np.ndarray, front_lateral_force: np.ndarray, dt: float) -> None:
        """One physics substep, in place: the road wheels follow the reference exactly."""
        self.reference_step(state, target, dt)
        state.steer = state.steer_reference.copy()


@dataclass(frozen=True)
class ColumnParams:
    """Steering column referred to the road-wheel angle [assumed values]: inertia J [kg m²],
    LuGre friction in N m and rad (F_c 3 N m, F_s 4.5 N m: Jeon's F_s/F_c = 1.5; bristle
    stiffness σ0 3000 N m/rad, 1 mrad of presliding at F_c; σ1 = sqrt(σ0 J)), pneumatic trail
    [m], EPS motor torque limit [N m]."""

    inertia: float = 0.3
    friction: LuGreParams = LuGreParams(
        sigma0=3000.0, sigma1=30.0, sigma2=0.5, coulomb=3.0, static=4.5, stribeck_velocity=0.02
    )
    pneumatic_trail: float = 0.03
    torque_max: float = 200.0


#: Servo gains for the column (E = ė + λe decays at k/J ≈ 67 1/s, e at λ = 40 1/s; the PID
#: rule then gives K_p = 800 N m/rad, K_d = 32 N m s/rad); the adaptive law starts from
#: the nominal inertia 0.3 kg m² and friction estimates off the truth (F_s 4 N m, F_c
#: 2.5 N m, F_v 0.3 N m s/rad against 4.5, 3 and 0.5).
COLUMN_SERVO_GAINS = AdaptiveGains(
    k=20.0,
    lam=40.0,
    gamma_mass=0.5,
    gamma_kd=5.0,
    gamma_static=5.0,
    gamma_coulomb=5.0,
    gamma_viscous=1.0,
    kd_max=20.0,
    mass0=0.3,
    static0=4.0,
    coulomb0=2.5,
    viscous0=0.3,
    stick_velocity=0.005,
)


class SteeringColumn:
    """EPS with a friction-loaded column and its position servo (see the module docstring).

    Args: num_envs; servo "pid" or "adaptive"; steering (range and reference rate); column
    (ColumnParams); gains (the servo's AdaptiveGains)."""

    def __init__(
        self,
        num_envs: int,
        servo: str,
        steering: SteeringParams = SteeringParams(),
        column: ColumnParams = ColumnParams(),
        gains: AdaptiveGains = COLUMN_SERVO_GAINS,
    ):
        if servo not in SERVOS:
            raise ValueError(f"servo={servo!r} is invalid: expected one of {list(SERVOS)}")
        self.angle_max = steering.angle_max
        self.reference_generator = steering
        self.column = column
        self.law = AdaptiveLaw(gains) if servo == "adaptive" else PIDLaw(gains)
        self.law.reset(num_envs)

    def clear(self, rows: np.ndarray) -> None:
        """New episodes in rows `rows`: the servo's integrator or estimates start again."""
        self.law.clear(rows)

    def advance(self, state: SteeringState, target: np.ndarray, front_lateral_force: np.ndarray, dt: float) -> None:
        """One physics substep of the servo and the column, in place."""
        reference_rate = self.reference_generator.reference_step(state, target, dt)
        error = state.steer_reference - state.steer
        command = self.law.control(error, reference_rate - state.steer_rate, np.zeros_like(error), state.steer_rate, dt)
        torque = np.clip(command, -self.column.torque_max, self.column.torque_max)
        plant = PlantState(state.steer, state.steer_rate, state.steer_bristle)
        lugre_step(
            plant,
            torque - self.column.pneumatic_trail * front_lateral_force,
            np.full_like(torque, self.column.inertia),
            self.column.friction,
            dt,
        )
        at_stop = np.abs(plant.position) >= self.angle_max
        state.steer = np.clip(plant.position, -self.angle_max, self.angle_max)
        state.steer_rate = np.where(at_stop & (plant.velocity * plant.position > 0), 0.0, plant.velocity)
        state.steer_bristle = plant.bristle
