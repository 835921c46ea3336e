"""What the longitudinal tasks (Traction-v0, MinimumTime-v0) share: the car built from the
config, its batched state, its sensors and the true signals for plots."""

from __future__ import annotations

from typing import Any

import numpy as np

from envs.config import build_vehicle
from envs.core import rng
from envs.core.tires.curves import slip_ratio
from envs.core.tires.wheel import motor_torque_limit
from envs.core.vehicles import longitudinal as lon
from envs.core.vehicles.presets import VehicleParams


class LongitudinalCar:
    """Base of a straight-line task: the car (`car`, public), rates, the physics state of N cars, sensors."""

    def __init__(self, num_envs: int, config: dict[str, Any]):
        self.num_envs = num_envs
        self.config = config
        self.car: VehicleParams = build_vehicle(config)
        self.arrays = lon.VehicleArrays.from_params(self.car)
        self.driven = self.car.driven_axles
        # Driven axles are contiguous columns (front, rear or both): a slice avoids copies.
        self.driven_columns = slice(int(self.driven[0]), int(self.driven[-1]) + 1)
        self.n_axles = len(self.driven)
        self.dt = 1.0 / config["policy_frequency"]
        self.n_substeps = config["simulation_frequency"] // config["policy_frequency"]
        self.noise = (config["speed_noise_std"], config["accel_noise_std"])
        self._noisy = self.noise[0] > 0 or self.noise[1] > 0
        self.state = lon.LongitudinalState.zeros(num_envs)
        self.dt_column = np.full(num_envs, self.dt)

    def check_drivable(self, env_name: str, speeds: np.ndarray, speed_keys: str) -> None:
        """Refuse a car whose motors cannot beat its own driving resistance at some speed it
        must drive (on a high-grip road): the episode's metrics would be meaningless or NaN."""
        speeds = np.asarray(speeds, dtype=np.float64)
        wheel_speed = np.broadcast_to((speeds * self.arrays.inv_radius)[:, None], (speeds.size, 2))
        torque = motor_torque_limit(wheel_speed, self.arrays)
        drive = lon.WHEELS_PER_AXLE * np.add.reduce(torque, axis=1) * self.arrays.inv_radius
        resistance = lon.driving_resistance(speeds, self.arrays.drag)
        weak = drive <= resistance
        if np.any(weak):
            v = float(speeds[np.argmax(weak)])
            raise ValueError(
                f"{env_name}: the car of vehicle/vehicle_params/drive cannot move at {v:.3g} m/s ({speed_keys}): "
                f"its motors give {drive[np.argmax(weak)]:.4g} N, its driving resistance is "
                f"{resistance[np.argmax(weak)]:.4g} N"
            )

    def sensors(self, index: Any, accel: np.ndarray, streams: np.ndarray, reset: bool) -> tuple[np.ndarray, ...]:
        """Measured (speed, driven wheel speeds r·ω, acceleration) of rows `index` and the
        advanced noise streams. Noise is drawn for all rows on steps; at reset it is off."""
        speed = self.state.speed[index]
        wheel = self.arrays.radius * self.state.wheel_speed[index][:, self.driven_columns]
        accel = np.asarray(accel, dtype=np.float64)
        if self._noisy and not reset:
            streams, z = rng.normal(streams, 2 + self.n_axles)
            speed = speed + self.noise[0] * z[:, 0]
            wheel = wheel + self.noise[0] * z[:, 2:]
            accel = accel + self.noise[1] * z[:, 1]
        return speed, wheel, accel, streams

    def trace_signals(self) -> dict[str, np.ndarray]:
        """True physical signals (driven axles) for plots: not seen by controllers."""
        wheel = self.arrays.radius * self.state.wheel_speed[:, self.driven]
        return {
            "time": self.steps * self.dt,
            "position": self.state.position.copy(),
            "speed": self.state.speed.copy(),
            "wheel_speed": wheel,
            "slip": slip_ratio(wheel, self.state.speed[:, None]),
            "motor_torque": self.state.motor_torque[:, self.driven].copy(),
        }

    steps: np.ndarray  # control steps of each row's episode so far (set by the task)
