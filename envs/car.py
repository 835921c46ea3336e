"""What the longitudinal tasks (Traction-v0, MinimumTime-v0) share: the car built from the
config, its batched state, its sensors, the action modes and the true signals for plots.

Action modes (keyword `action_mode`, like highway-env's action types): `"torque"` (the default)
takes the action as the motor torque per driven axle / T_max; `"slip_target"` takes it as a slip
ratio command λ* = a · `slip_target_max` per driven axle, tracked by the env's inner slip ratio
control loop (SRC, Fuse-thesis Fig. 18, docs/design.md#slip-ratio-control: the `src` baseline's
`src_torque` with its gains) from the measured speeds the observation shows, whose torque then
drives the unchanged physics. The loop runs once per control period unless MinimumTime-v0's
`slip_control_frequency` sets a faster rate: then it runs that often inside each period, reading the speed sensors at each
of its ticks as the observation would show them, so an agent can decide slower than the slip
dynamics without the loop slowing with it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from envs.config import Domain, build_vehicle, choice, is_finite_number, number, optional, with_domain
from envs.core import rng
from envs.core.control.slip_control import src_gains, src_torque
from envs.core.tires.curves import slip_ratio
from envs.core.tires.wheel import motor_torque_limit
from envs.core.vehicles import longitudinal as lon
from envs.core.vehicles.presets import VehicleParams

#: The action modes: what an action a ∈ [−1, 1] per driven axle commands.
ACTION_MODES = ("torque", "slip_target")
#: Upper end (open) of `slip_target_max`: the SRC baseline's limit on |λ*|.
SLIP_TARGET_LIMIT = 0.9
#: The action-mode keywords with their defaults. slip_target_max 0.4 covers the peak slips of the
#: surface library (0.015 on ice to 0.40 on dry cobblestone; λp0 0.16 of the Magic-Formula curves) at
#: |a| ≤ 1 with room to brake (a < 0); ω_n 15 rad/s is the `src` baseline's (the thesis' simulations).
ACTION_DEFAULTS = {"action_mode": "torque", "slip_target_max": 0.4, "slip_control_natural_frequency": 15.0}
#: The keywords that set what an action means: an agent is scored on an env built with the values
#: it was trained with (`envs.observation_keywords` reads the task modules' `ACTION_KEYWORDS`).
ACTION_KEYWORDS = tuple(ACTION_DEFAULTS)
#: MinimumTime-v0's rate of the slip-target mode's inner loop in Hz (an env without the keyword runs
#: the loop at the control rate): None runs it once per action; a multiple of `policy_frequency` that
#: divides `simulation_frequency` runs it that often inside each control period (decisions at 100 Hz
#: over a 500 Hz loop, as a drive's own slip controller runs under a slower planner).
SLIP_RATE_DEFAULTS = {"slip_control_frequency": None}


def _slip_target_max(key: str, value: Any) -> float:
    """A number in (0, 0.9), both ends open."""
    if not (is_finite_number(value) and 0.0 < value < SLIP_TARGET_LIMIT):
        raise ValueError(f"{key}={value!r} is invalid: expected a slip ratio in (0, {SLIP_TARGET_LIMIT})")
    return float(value)


with_domain(
    _slip_target_max,
    Domain("number", 0.0, float(np.nextafter(SLIP_TARGET_LIMIT, 0.0)), low_open=True),
)

ACTION_VALIDATORS = {
    "action_mode": choice(ACTION_MODES),
    "slip_target_max": _slip_target_max,
    "slip_control_natural_frequency": number(1.0, 100.0),
}
SLIP_RATE_VALIDATORS = {"slip_control_frequency": optional(number(10, 50000, integer=True))}


def check_slip_rate(env_name: str, config: dict[str, Any]) -> None:
    """`slip_control_frequency`, when set, needs the slip-target mode and a rate between the control and
    physics rates that both divide into whole ticks."""
    rate = config["slip_control_frequency"]
    if rate is None:
        return
    prefix = f"{env_name}: slip_control_frequency={rate} is invalid"
    if config["action_mode"] != "slip_target":
        raise ValueError(
            f"{prefix}: it sets the rate of the slip_target mode's loop (action_mode={config['action_mode']!r})"
        )
    if rate % config["policy_frequency"] or config["simulation_frequency"] % rate:
        raise ValueError(
            f"{prefix}: expected a multiple of policy_frequency={config['policy_frequency']} that divides "
            f"simulation_frequency={config['simulation_frequency']}"
        )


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
        self.action_mode = config["action_mode"]
        # Ticks of the slip loop per control period (1: once per action, at the control rate).
        slip_rate = config.get("slip_control_frequency") or config["policy_frequency"]
        self.slip_ticks = slip_rate // config["policy_frequency"]
        if self.action_mode == "slip_target":
            # The `src` baseline's loop: gains for the preset's λp0 (the nominal inertia), ζ = 1.
            self.slip_target_max = config["slip_target_max"]
            self.slip_torque_max = np.asarray(self.car.motor_torque_max, dtype=np.float64)[self.driven]
            self.slip_kp, self.slip_ki = src_gains(
                self.car,
                self.driven,
                self.car.lambda_p0,
                config["slip_control_natural_frequency"],
                1.0,
                2 * self.n_axles,
            )

    def drive(
        self, action: np.ndarray, integral: np.ndarray, road: Any, streams: np.ndarray
    ) -> tuple[lon.StepRecord, np.ndarray, np.ndarray]:
        """Advance the physics one control period under the clipped action: (the period's record, the
        slip loop's new integral, the advanced noise streams). Torque mode holds the torque; slip-target
        mode runs the SRC loop (`src_torque`) towards λ* = a · slip_target_max `slip_ticks` times, the
        first on the measured speeds of the current observation (noise and float32 rounding included:
        what a controller reads), each later one on the sensors read afresh, as the observation would
        show them (noise drawn from `streams`, as an observation draws it)."""
        ticks = self.slip_ticks if self.action_mode == "slip_target" else 1
        substeps = self.n_substeps // ticks
        dt = self.dt / self.n_substeps
        speed_start = self.state.speed
        for tick in range(ticks):
            if tick:
                speed, wheel, _, streams = self.sensors(slice(None), np.zeros(self.num_envs), streams, False)
                layout = self.observation_layout
                speed, wheel = layout.carried("speed", speed[:, None]), layout.carried("wheel_speed", wheel)
                torque, integral = self._slip_loop(action, speed, wheel, integral)
            else:
                torque, integral = self.torque_action(action, integral)
            record = lon.step(self.arrays, self.state, torque * self.arrays.torque_max, road, dt, substeps)
        if ticks > 1:  # the record's mean acceleration is over its last tick: take the whole period's
            record.mean_accel = (self.state.speed - speed_start) * (1.0 / self.dt)
        return record, integral, streams

    def torque_action(self, action: np.ndarray, integral: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(motor torque per driven axle / T_max, the slip loop's new integral) for the clipped
        action. Torque mode: the action itself. Slip-target mode: one tick of the SRC loop towards
        λ* = a · slip_target_max on the measured speed and wheel speeds of the current observation."""
        if self.action_mode == "torque":
            return action, integral
        return self._slip_loop(action, *self._measured_speeds(), integral)

    def _slip_loop(
        self, action: np.ndarray, speed: np.ndarray, wheel: np.ndarray, integral: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """One tick of the SRC loop on measured speeds: (torque / T_max, the new integral)."""
        torque, integral = src_torque(
            speed,
            wheel,
            action * self.slip_target_max,
            integral,
            self.slip_kp,
            self.slip_ki,
            self.dt / self.slip_ticks,
            self.slip_torque_max,
        )
        return torque / self.slip_torque_max, integral

    def _measured_speeds(self) -> tuple[np.ndarray, np.ndarray]:
        """(V (N, 1), r·ω (N, A)) [m/s] decoded from the current observation, as
        `ObservationLayout.decode` gives them to a baseline."""
        layout, obs = self.observation_layout, self.obs
        scales = {block.name: block.scale for block in layout.blocks}
        speed = np.asarray(obs[:, layout.slice("speed")], dtype=np.float64) * scales["speed"]
        wheel = np.asarray(obs[:, layout.slice("wheel_speed")], dtype=np.float64) * scales["wheel_speed"]
        return speed, wheel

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
    observation_layout: Any  # the task's resolved observation layout (set by the task)
    obs: np.ndarray  # the task's current observations (set by the task)
