"""A highway-env `Vehicle` that moves by chassis-gym's planar four-wheel model (Cornering-v0's physics), so
highway-env roads and scenarios can be driven with combined-slip tire physics.

highway-env calls `act(action)` with its continuous action dict {"steering": δ [rad],
"acceleration": a [m/s²]} and `step(dt)` each simulation step. Here the steering is the EPS
angle command (±0.35 rad, rate-limited), and the acceleration becomes an equal torque on the
four in-wheel motors, T = (M a + F_drag) r / 4, so a straight-line request is met while the
tires have grip; the tires (λ-Method, brush or combined Magic Formula on μmax) decide what
the car actually does. Position, heading and speed are written back for highway-env's lanes,
collisions and graphics.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from highway_env.vehicle.kinematics import Vehicle

from envs.core.tires.combined_slip import TIRE_MODELS, TireParams
from envs.core.vehicles.longitudinal import driving_resistance
from envs.core.vehicles.planar import PlanarGeometry, PlanarState, planar_step
from envs.core.vehicles.presets import FPEV2_KANON, VehicleParams
from envs.core.vehicles.steering import SteeringParams


class CombinedSlipVehicle(Vehicle):
    """highway-env vehicle on the planar four-wheel model (FPEV2-Kanon by default).

    Args: road, position, heading, speed as for highway-env's `Vehicle`; tire_model (one of
    `TIRE_MODELS`), params (VehicleParams), mu_max (road friction), phi (brush/MF stiffness
    ratio), substep [s] (physics step inside highway-env's step)."""

    def __init__(
        self,
        road: Any,
        position: Any,
        heading: float = 0.0,
        speed: float = 0.0,
        tire_model: str = "magic_formula",
        params: VehicleParams = FPEV2_KANON,
        mu_max: float = 1.0,
        phi: float = 0.8,
        substep: float = 1e-3,
    ):
        if tire_model not in TIRE_MODELS:
            raise ValueError(f"tire_model={tire_model!r} is invalid: expected one of {list(TIRE_MODELS)}")
        super().__init__(road, position, heading, speed)
        self.tire_model, self.params, self.substep = tire_model, params, substep
        self.geometry = PlanarGeometry.of(params)
        self.steering = SteeringParams()
        self.tire = TireParams(np.full((1, 4), mu_max), np.full((1, 4), params.lambda_p0), np.full((1, 4), phi))
        self.planar = PlanarState.rolling(1, speed)
        self.planar.x[:], self.planar.y[:], self.planar.heading[:] = self.position[0], self.position[1], heading

    def wheel_torques(self, acceleration: float) -> np.ndarray:
        """Equal motor torques (1, 4) [N m] for a longitudinal acceleration request."""
        p = self.params
        drag = driving_resistance(float(self.planar.vx[0]), p.drag)
        return np.full((1, 4), (p.mass * acceleration + drag) * p.wheel_radius / 4.0)

    def step(self, dt: float) -> None:
        self.clip_actions()
        count = max(int(round(dt / self.substep)), 1)
        torque = self.wheel_torques(self.action["acceleration"])
        steer = np.array([self.action["steering"]])
        planar_step(
            self.tire_model,
            self.params,
            self.geometry,
            self.steering,
            self.planar,
            self.tire,
            torque,
            steer,
            dt / count,
            count,
        )
        state = self.planar
        self.position = np.array([state.x[0], state.y[0]])
        self.heading = float(state.heading[0])
        self.speed = float(np.hypot(state.vx[0], state.vy[0]))
        self.on_state_update()
