"""chassis/Traction-v0: all-out straight-line acceleration with in-wheel motors."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from envs.batched import TaskEnv, TaskVectorEnv
from envs.car import ACTION_DEFAULTS, ACTION_VALIDATORS, LongitudinalCar
from envs.car import ACTION_KEYWORDS as ACTION_KEYWORDS  # what an action means: scored with the trained values
from envs.config import (
    CAR_DOC,
    VEHICLE_DEFAULTS,
    VEHICLE_VALIDATORS,
    Domain,
    check_rates,
    choice,
    interval_map,
    is_finite_number,
    number,
    number_or_range,
    resolve_config,
    speed_window,
    with_domain,
)
from envs.core import rng
from envs.core.batch import BatchState, batch_field
from envs.core.constants import GRAVITY
from envs.core.roads.surfaces import (
    MU_MAX_RANGE,
    SLIP_PEAK,
    SURFACES,
    RoadBatch,
    Surface,
    is_mu_max,
    resolve_surface,
    surface_at,
)
from envs.core.tires.curves import slip_ratio
from envs.core.vehicles import longitudinal as lon
from envs.task import Block, ObservationLayout, Score, StagedTask, public_data

#: Speed scale of the observation [m/s]: the scenarios run between 2 and 20 m/s.
SPEED_SCALE = 20.0
#: Integration step of the physical-limit rollout [s].
ORACLE_DT = 0.005
#: Uniform draws per reset and environment (always the same count, so streams stay aligned).
RESET_DRAWS = 6
METRICS = (
    "mean_accel",
    "time_to_target",
    "traction_efficiency",
    "peak_slip",
    "oracle_mean_accel",
    "oracle_time_to_target",
    "limit_ratio",
)

#: Episode metrics that are NaN in a documented case (all others are always finite).
MAY_BE_NAN = {
    "time_to_target": "no speed_window, or its v_high not reached",
    "oracle_time_to_target": "no speed_window, or the limit car does not reach its v_high",
}

#: Default scenario surfaces and weights: mostly surfaces where the road, not the motor, limits
#: the FPEV2-Kanon (its motors give ≈1.7 kN per wheel < μN on dry asphalt or cobblestone).
DEFAULT_SURFACES = ("dry_asphalt", "dry_cobblestone", "wet_asphalt", "wet_cobblestone", "snow", "ice")
DEFAULT_SURFACE_WEIGHTS = (0.1, 0.1, 0.2, 0.2, 0.2, 0.2)
LOW_MU_SURFACES = ("wet_cobblestone", "snow", "ice")


#: The observation, A = number of driven axles (set by the car: `vehicle`, `drive`, `vehicle_params`,
#: which also size the action): an agent is scored on an env built with the values it was trained with.
OBSERVATION = ObservationLayout(
    (
        Block("speed", "vehicle speed V", "m/s", SPEED_SCALE, 5.0),
        Block("wheel_speed", "wheel speed r·ω of each driven axle", "m/s", SPEED_SCALE, 5.0, "A"),
        Block("accel", "longitudinal acceleration (accelerometer, mean over the period)", "m/s²", GRAVITY, 5.0),
        Block("slip", "slip ratio of each driven axle, from the measured speeds", "–", 1.0, 1.0, "A"),
        Block("previous_action", "previous (clipped) action", "–", 1.0, 1.0, "A"),
    ),
    sizes={"A": ("vehicle", "drive", "vehicle_params")},
)


def default_config() -> dict[str, Any]:
    """Every keyword of Traction-v0 with its default (the `default` scenario)."""
    return {
        "scenario": "default",
        **VEHICLE_DEFAULTS,
        "surface": DEFAULT_SURFACES,
        "surface_weights": DEFAULT_SURFACE_WEIGHTS,
        "friction_map": None,
        "patch_probability": 0.5,
        "patch_surfaces": LOW_MU_SURFACES,
        "patch_start": (3.0, 15.0),
        "patch_length": (3.0, 10.0),
        "v_initial": (2.0, 6.0),
        "duration": 3.0,
        "policy_frequency": 500,
        "simulation_frequency": 500,
        "speed_window": None,
        "speed_noise_std": 0.0,
        "accel_noise_std": 0.0,
        "action_rate_weight": 0.0,
        **ACTION_DEFAULTS,
    }


SCENARIOS: dict[str, dict[str, Any]] = {
    "default": {},
    # Fuse-thesis Tab. 15: E-Runner, front-wheel drive, mean acceleration from 10 to 15 m/s.
    "tab15": {
        "vehicle": "e_runner",
        "drive": "fwd",
        "surface": "e_runner_track",
        "surface_weights": None,
        "patch_probability": 0.0,
        "v_initial": 10.0,
        "duration": 2.5,
        "speed_window": (10.0, 15.0),
        # [assumed] the in-wheel motor controller's rate in the test (1 ms, typical of the
        # lab's drives); the thesis' SRC gains need it (at 5 ms they ring on this car).
        "policy_frequency": 1000,
        "simulation_frequency": 1000,
    },
    # Held-out test distribution (train on `default`): what the slip controller depends on is
    # shifted. Surfaces: plain μmax numbers between the library's peaks (ice 0.05, snow 0.19,
    # wet cobblestone 0.38, wet asphalt 0.80) give Magic-Formula curves, a curve family the
    # default never shows, mixed with three road-limited library surfaces; patches of other
    # surfaces, longer (10–25 m, so the car settles on them) and more often; faster starts
    # (6–9 m/s: the slip ratio answers a torque change more slowly, λ̇ ∝ 1/V, and the motors'
    # power limit, P/ω below the torque limit above ≈ 12 m/s, binds for more of the run). Car,
    # rates and noise as in `default` (the car sets the spaces).
    "test": {
        "surface": (0.1, 0.15, 0.25, 0.45, 0.7, "wet_asphalt", "wet_cobblestone", "snow"),
        "surface_weights": None,
        "patch_probability": 0.7,
        "patch_surfaces": (0.08, 0.3, "ice", "snow"),
        "patch_start": (5.0, 20.0),
        "patch_length": (10.0, 25.0),
        "v_initial": (6.0, 9.0),
    },
}

#: The leaderboard's per-episode score (envs.task.Score): 0 = `full_throttle` on the same episode, 1 = the limit.
SCORE = Score(
    "mean_accel",
    "full_throttle",
    "oracle_mean_accel",
    floor=0.05,
    why="Full throttle is the car without slip control and the oracle the most road and motors allow, so a score "
    "is the share of that gap an agent closes; the 0.05 m/s² floor (under 2 % of the mean) covers motor-limited "
    "roads, where full throttle already is the limit.",
)


def make_config(kwargs: dict[str, Any]) -> dict[str, Any]:
    """Validated configuration of Traction-v0 (defaults ← scenario ← kwargs)."""
    kwargs = dict(kwargs)
    if "surface" in kwargs and "surface_weights" not in kwargs:
        kwargs["surface_weights"] = None  # the default weights belong to the default list
    config = resolve_config("Traction-v0", default_config(), VALIDATORS, SCENARIOS, kwargs)
    window, v_initial = config["speed_window"], config["v_initial"]
    if window is not None and v_initial[1] >= window[1]:
        raise ValueError(
            f"Traction-v0: v_initial={kwargs.get('v_initial', v_initial)!r} is invalid: "
            f"it must stay below the speed_window's v_high {window[1]}"
        )
    check_rates("Traction-v0", config)
    if round(config["duration"] * config["policy_frequency"]) < 1:
        raise ValueError(
            f"Traction-v0: duration={config['duration']} is invalid: "
            f"shorter than one control period 1/{config['policy_frequency']} s"
        )
    return config


def _surface_list(key: str, value: Any) -> tuple:
    items = value if isinstance(value, (list, tuple)) else (value,)
    if len(items) == 0:
        raise ValueError(f"{key}={value!r} is invalid: expected a surface name, a number mu_max, or a list of them")
    for item in items:
        if isinstance(item, Surface):
            continue
        if isinstance(item, str):
            if item not in SURFACES:
                raise ValueError(
                    f"{key}={value!r} is invalid: unknown surface {item!r}, choose from {sorted(SURFACES)}"
                )
        elif not is_mu_max(item):
            raise ValueError(
                f"{key}={value!r} is invalid: {item!r} is neither a surface name nor a mu_max in {list(MU_MAX_RANGE)}"
            )
    return tuple(items)


def _weights(key: str, value: Any) -> Any:
    if value is None:
        return None
    if not (isinstance(value, (list, tuple)) and len(value) > 0 and all(is_finite_number(w) and w >= 0 for w in value)):
        raise ValueError(f"{key}={value!r} is invalid: expected None or a list of finite non-negative weights")
    if sum(value) <= 0:
        raise ValueError(f"{key}={value!r} is invalid: the weights must not all be zero")
    return tuple(float(w) for w in value)


def _patch_surface(key: str, value: Any, item: Any) -> Any:
    if isinstance(item, (list, tuple)):
        raise ValueError(f"{key}={value!r} is invalid: each patch has one surface name or mu_max, got {item!r}")
    _surface_list(key, item)
    return item


SURFACE_EXAMPLES = ("snow", "ice", 0.01, 2.0, ("dry_asphalt", "ice"), (0.3, "wet_cobblestone", 1.2))
with_domain(_surface_list, Domain("examples", examples=SURFACE_EXAMPLES))
with_domain(_weights, Domain("examples", examples=(None,)))

VALIDATORS = {
    "scenario": choice(tuple(SCENARIOS)),
    **VEHICLE_VALIDATORS,
    "surface": _surface_list,
    "surface_weights": _weights,
    "friction_map": interval_map(
        _patch_surface, "surface_or_mu", examples=(((5.0, 12.0, "ice"),), ((0.0, 1.0, 0.01), (2.0, 40.0, 2.0)))
    ),
    "patch_probability": number(0.0, 1.0),
    "patch_surfaces": _surface_list,
    "patch_start": number_or_range(0.0, 1000.0),
    "patch_length": number_or_range(0.0, 1000.0),
    "v_initial": number_or_range(0.0, 40.0),
    "duration": number(0.01, 600.0),
    "policy_frequency": number(10, 10000, integer=True),
    "simulation_frequency": number(100, 50000, integer=True),
    "speed_window": speed_window,
    "speed_noise_std": number(0.0, 10.0),
    "accel_noise_std": number(0.0, 10.0),
    "action_rate_weight": number(0.0, 1e3),
    **ACTION_VALIDATORS,
}


@dataclass
class SpeedWindow(BatchState):
    """Start and end of the metric's speed window for a batch (crossing times interpolated)."""

    t_start: np.ndarray = batch_field(fill=np.nan)
    v_start: np.ndarray = batch_field(fill=np.nan)
    t_end: np.ndarray = batch_field(fill=np.nan)
    v_end: np.ndarray = batch_field(fill=np.nan)

    def reset(self, index: np.ndarray, speed: np.ndarray, low: float) -> None:
        started = speed >= low
        self.t_start[index] = np.where(started, 0.0, np.nan)
        self.v_start[index] = np.where(started, speed, np.nan)
        self.t_end[index] = np.nan
        self.v_end[index] = np.nan

    def update(
        self, t_prev: np.ndarray, v_prev: np.ndarray, v_new: np.ndarray, dt: float, low: float, high: float
    ) -> None:
        rise = np.maximum(v_new - v_prev, 1e-12)
        start = np.isnan(self.t_start) & (v_new >= low)
        self.t_start = np.where(start, t_prev + dt * (low - v_prev) / rise, self.t_start)
        self.v_start = np.where(start, low, self.v_start)
        end = ~np.isnan(self.t_start) & np.isnan(self.t_end) & (v_new >= high)
        self.t_end = np.where(end, t_prev + dt * (high - v_prev) / rise, self.t_end)
        self.v_end = np.where(end, high, self.v_end)

    def result(self, index: np.ndarray, t: np.ndarray, v: np.ndarray, v0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(mean acceleration, time from window start to end or NaN) for rows `index`."""
        t_start, v_start = self.t_start[index], self.v_start[index]
        never = np.isnan(t_start)  # never reached the window: mean over the run
        t_start = np.where(never, 0.0, t_start)
        v_start = np.where(never, v0, v_start)
        reached = ~np.isnan(self.t_end[index])
        t_end = np.where(reached, self.t_end[index], t)
        v_end = np.where(reached, self.v_end[index], v)
        mean = (v_end - v_start) / np.maximum(t_end - t_start, 1e-9)
        return mean, np.where(reached, t_end - t_start, np.nan)


@dataclass
class Episode(BatchState):
    """Per-episode state besides the car's: start speed, the previous command, the slip loop's
    integrator (action_mode="slip_target") and the metrics' sums (per wheel position: front, rear)."""

    speed0: np.ndarray = batch_field()
    previous_action: np.ndarray = batch_field(("axles",))
    slip_integral: np.ndarray = batch_field(("axles",))
    sum_force: np.ndarray = batch_field((2,))
    sum_capacity: np.ndarray = batch_field((2,))
    peak_slip: np.ndarray = batch_field((2,))


class TractionTask(LongitudinalCar, StagedTask):
    """Batched task logic of Traction-v0; the single env is a batch of one.

    Owns the physics state (envs.core), the scenario draws, sensors, reward and metrics.
    """

    def __init__(self, num_envs: int, config: dict[str, Any]):
        super().__init__(num_envs, config)
        self.check_drivable("Traction-v0", np.linspace(*config["v_initial"], 9), "v_initial")
        vehicle = self.car
        self.driven_mask = np.asarray(vehicle.driven, dtype=np.float64)
        self.max_steps = int(round(config["duration"] * config["policy_frequency"]))
        self.window = config["speed_window"] or (-np.inf, np.inf)

        lp0 = vehicle.lambda_p0
        self.surfaces = [resolve_surface(s, lp0) for s in config["surface"]]
        weights = config["surface_weights"] or (1.0,) * len(self.surfaces)
        if len(weights) != len(self.surfaces):
            raise ValueError(f"surface_weights has {len(weights)} entries for {len(self.surfaces)} surfaces")
        self.surface_cdf = np.cumsum(weights) / np.sum(weights)
        self.surface_table = np.stack([s.vector for s in self.surfaces])
        self.patch_table = np.stack([resolve_surface(s, lp0).vector for s in config["patch_surfaces"]])
        fixed = config["friction_map"]
        self.fixed_patches = None if fixed is None else [(a, b, resolve_surface(s, lp0)) for a, b, s in fixed]
        n_patches = len(fixed) if fixed is not None else 1

        self.road = RoadBatch.zeros(num_envs, patches=n_patches)
        self.streams = rng.seed_states(np.arange(num_envs))
        self.steps = np.zeros(num_envs, dtype=np.int64)
        self.episode = Episode.zeros(num_envs, axles=self.n_axles)
        self.action_change = np.zeros(num_envs)  # ‖a_t − a_{t−1}‖² of the last step
        self.no_penalty = np.zeros(num_envs)  # the action-rate term at weight 0 (no allocation per step)
        self.car_window = SpeedWindow.zeros(num_envs)
        self.oracle_mean_accel = np.zeros(num_envs)
        self.oracle_time_to_target = np.zeros(num_envs)
        self.observation_layout = OBSERVATION.resolve(A=self.n_axles)
        self.obs = self.observation_layout.zeros(num_envs)
        self.slip_peak = np.zeros((num_envs, self.n_axles))  # privileged, for info["oracle_slip_peak"]
        self.single_action_space = spaces.Box(-1.0, 1.0, (self.n_axles,), np.float32)
        self.single_observation_space = self.observation_layout.space()
        self.primary_metric = SCORE.primary

    # ---------------------------------------------------------------- reset
    def reset(self, index: np.ndarray) -> None:
        """Draw new episodes for rows `index` from their own streams."""
        cfg = self.config
        self.streams[index], u = rng.uniform(self.streams[index], RESET_DRAWS)
        pick = np.minimum(np.searchsorted(self.surface_cdf, u[:, 0], side="right"), len(self.surfaces) - 1)
        self.road.base[index] = self.surface_table[pick]
        if self.fixed_patches is not None:
            for k, (x_start, x_end, surface) in enumerate(self.fixed_patches):
                self.road.patch_start[index, k] = x_start
                self.road.patch_end[index, k] = x_end
                self.road.patch[index, k] = surface.vector
        else:
            present = u[:, 2] < cfg["patch_probability"]
            patch_pick = np.minimum((u[:, 3] * len(self.patch_table)).astype(int), len(self.patch_table) - 1)
            start = rng.draw(cfg["patch_start"], u[:, 4])
            self.road.patch_start[index, 0] = start
            self.road.patch_end[index, 0] = np.where(present, start + rng.draw(cfg["patch_length"], u[:, 5]), start)
            self.road.patch[index, 0] = self.patch_table[patch_pick]

        self.road.refresh_families()
        speed = rng.draw(cfg["v_initial"], u[:, 1])
        self.state.set_rolling(index, speed, self.arrays.radius)
        self.steps[index] = 0
        self.episode.clear(index)
        self.episode.speed0[index] = speed
        self.car_window.reset(index, speed, self.window[0])
        road = self.road.take(index)
        position = self.state.position[index][:, None] + self.arrays.axle_offset
        self.slip_peak[index] = surface_at(road, position)[..., SLIP_PEAK][:, self.driven]
        self.oracle_mean_accel[index], self.oracle_time_to_target[index] = self._oracle(road, speed)
        self.observe(index, None)

    def _oracle(self, road: RoadBatch, speed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Physical limit of the episodes starting now: (mean accel, time to target).

        The limit car's trajectory does not depend on the actions, so it is integrated at
        reset over the whole episode (Heun, ORACLE_DT = 5 ms: within 0.3 % of a 0.5 ms
        reference, tested) with the same metric window as the car.
        """
        duration = self.max_steps * self.dt
        n_steps = max(1, int(np.ceil(duration / ORACLE_DT - 1e-9)))
        dt = duration / n_steps
        n = speed.shape[0]
        ideal = lon.IdealState(np.zeros(n), speed.copy(), np.zeros(n))
        window = SpeedWindow.zeros(n)
        rows = np.arange(n)
        window.reset(rows, speed, self.window[0])
        windowed = self.config["speed_window"] is not None
        for k in range(n_steps):  # loop over time, not environments
            before = ideal.speed
            lon.ideal_step(ideal, road, self.arrays, dt)
            if windowed:
                window.update(np.full(n, k * dt), before, ideal.speed, dt, *self.window)
        return window.result(rows, np.full(n, duration), ideal.speed, speed)

    # ---------------------------------------------------------------- step stages
    def advance(self, action: np.ndarray) -> lon.StepRecord:
        """Motor commands → physics substeps; the speed window's crossing times."""
        # (N, A) → (N, 2): with one driven axle the column broadcasts; the undriven axle's
        # torque limit is zero.
        speed_prev = self.state.speed
        t_prev = self.steps * self.dt
        record, self.episode.slip_integral, self.streams = self.drive(
            action, self.episode.slip_integral, self.road, self.streams
        )
        if self.config["speed_window"] is not None:
            self.car_window.update(t_prev, speed_prev, self.state.speed, self.dt, *self.window)
        if self.config["action_rate_weight"]:
            self.action_change = np.add.reduce(np.square(action - self.episode.previous_action), axis=1)
        self.episode.previous_action[:] = action
        self.slip_peak = record.slip_peak[:, self.driven_columns]
        return record

    def reward_terms(self, action: np.ndarray, record: lon.StepRecord) -> dict[str, np.ndarray]:
        weight = self.config["action_rate_weight"]
        return {
            "reward_accel": record.mean_accel * (1.0 / GRAVITY),
            "reward_action_rate": -weight * self.action_change if weight else self.no_penalty,
        }

    def accumulate(self, record: lon.StepRecord) -> None:
        """Per-wheel sums; the undriven wheels are masked out at the episode end."""
        episode = self.episode
        episode.sum_force += record.tire_force
        episode.sum_capacity += record.mu_max * record.normal_load
        np.maximum(episode.peak_slip, np.abs(record.slip), out=episode.peak_slip)

    def step_info(self) -> dict[str, np.ndarray]:
        """Per-step info: the control period and, privileged, the true peak slip per axle."""
        return {"dt": self.dt_column.copy(), "oracle_slip_peak": self.slip_peak.copy()}

    def render_frame(self, i: int) -> np.ndarray:
        from envs.render.traction import render_frame

        return render_frame(self, i)

    def observe(self, index: Any, record: lon.StepRecord | None) -> None:
        """Sensors → scaled observation rows. Noise is drawn for all rows on steps; the
        observation returned by reset (record None) is noise-free."""
        reset = record is None
        accel = np.zeros(len(index)) if reset else record.mean_accel
        speed, wheel, accel, self.streams = self.sensors(index, accel, self.streams, reset)
        self.observation_layout.write(
            self.obs,
            index,
            speed=speed,
            wheel_speed=wheel,
            accel=accel,
            slip=slip_ratio(wheel, speed[:, None]),
            previous_action=self.episode.previous_action[index],
        )

    # ---------------------------------------------------------------- metrics
    def episode_metrics(self, index: np.ndarray) -> dict[str, np.ndarray]:
        """Reward-independent metrics in physical units for rows `index` (episode end)."""
        t = self.steps[index] * self.dt
        episode = self.episode.take(index)
        mean, time_to = self.car_window.result(index, t, self.state.speed[index], episode.speed0)
        ideal_mean = self.oracle_mean_accel[index]
        return {
            "mean_accel": mean,
            "time_to_target": time_to,
            "traction_efficiency": (episode.sum_force @ self.driven_mask)
            / np.maximum(episode.sum_capacity @ self.driven_mask, 1e-9),
            "peak_slip": np.max(episode.peak_slip * self.driven_mask, axis=1),
            "oracle_mean_accel": ideal_mean,
            "oracle_time_to_target": self.oracle_time_to_target[index],
            "limit_ratio": mean / np.where(np.abs(ideal_mean) > 1e-9, ideal_mean, np.nan),
        }


def make_task(num_envs: int, kwargs: dict[str, Any]) -> TractionTask:
    return TractionTask(num_envs, make_config(kwargs))


class TractionEnv(TaskEnv):
    """
    ## Description

    All-out straight-line acceleration of an in-wheel-motor electric car (Fuse-thesis §3,
    docs/design.md#traction-v0). The agent commands the torque of each driven axle; how much of it the
    road takes depends on the wheel's slip ratio λ = (V_w − V)/max(|V_w|, |V|) (eq. 2-15) and
    the surface's λ-μ curve, which the agent does not observe. Too little torque wastes grip,
    too much spins the wheel past the peak of the curve. The thesis' answer is slip ratio
    control (SRC: hold λ at the optimum, Fig. 18), shipped as the `src` baseline.

    Physics (envs.core): per-wheel rotational dynamics J ω̇ = T − r μ(λ)N, motor torque and
    power limits with a first-order lag, load transfer (eqs. 4-4, 4-5), driving resistance
    a + b|V| + cV² (eq. 3-5), a friction map μmax(X) looked up under each axle (a patch reaches
    the front axle first). Surfaces are the Burckhardt library (dry/wet asphalt, dry/wet
    cobblestone, snow, ice), Magic Formula curves for a plain number μmax (peak at the car's
    λp0), and the E-Runner track curve calibrated to Tab. 15 (docs/calibration.md).

    On high-μ surfaces the FPEV2-Kanon is motor-limited (500 N m / 0.302 m ≈ 1.66 kN per wheel
    < μN ≈ 2.4 kN on dry asphalt), so full throttle is already optimal there. The `default`
    scenario therefore draws mostly surfaces where the road is the limit (wet asphalt, wet
    cobblestone, snow, ice: weight 0.8; dry asphalt and dry cobblestone: 0.2).

    ## Action Space

    `Box(-1, 1, (A,), float32)`, A = number of driven axles (2 for the FPEV2-Kanon's 4WD, 1 for
    the E-Runner's FWD). In the default `action_mode="torque"`: the torque of both wheels of each
    driven axle (front first) as a fraction of the motor's torque limit; negative values brake
    (regeneration). Values outside [−1, 1] are clipped; NaN or inf raise `ValueError`. The motor
    then limits the torque to P_max/|ω| and fades it near its maximum speed, with a 5 ms lag.

    `action_mode="slip_target"` (like highway-env's action types: the abstraction a control engineer
    gives a learner): a ∈ [−1, 1] per driven axle commands the slip ratio λ* = a·`slip_target_max`
    (negative: braking slip), and the env's inner slip ratio control loop tracks it at the control
    rate: the `src` baseline's law (`envs.core.control.slip_control.src_torque`: V_w* = V/(1 − λ*)
    driving, V(1 + λ*) braking, PI with gains for a double pole at `slip_control_natural_frequency`
    on the adhesion inertia at the car's λp0, ζ = 1, conditional-integration anti-windup) on the
    measured speed and wheel speeds exactly as the observation shows them (sensor noise and float32
    rounding included), its integrator per row and episode (cleared at reset). Its torque / T_max
    then goes through the same motor limits, lag and physics. A constant a = 0.16/0.4 is the `src`
    baseline's episode (tests/test_action_modes.py). `previous_action` is then the previous slip
    command a. The baselines act on torques and refuse an env in this mode.

    ## Observation Space

    `Box(-high, high, (2 + 3A,), float32)`, clipped to the bounds below; what the car's sensors
    give (optional Gaussian noise), never the surface. The blocks in vector order (an entry is the
    physical value divided by its scaling; `env.observation_layout.decode(obs)` gives the values back by name):

    | Observation | Name | Width | Unit | Scaling | Bound |
    |---|---|---|---|---|---|
    | vehicle speed V | `speed` | 1 | m/s | / 20 | ±5 |
    | wheel speed r·ω of each driven axle | `wheel_speed` | A | m/s | / 20 | ±5 |
    | longitudinal acceleration (accelerometer, mean over the period) | `accel` | 1 | m/s² | / 9.81 | ±5 |
    | slip ratio of each driven axle, from the measured speeds | `slip` | A | – | 1 | ±1 |
    | previous (clipped) action | `previous_action` | A | – | 1 | ±1 |

    Rates. Control and physics run at 500 Hz by default (2 ms), not a 10 ms period (docs/design.md#traction-v0):
    the thesis' SRC gains (double pole at 15 rad/s on the adhesion inertia) make the loop
    gain K_p r Δt / J_w ≈ 5 at 10 ms — the slip loop rings or goes unstable on low-μ
    surfaces — and ≈ 1 at 2 ms; in-wheel motor drives run their slip control at 1 kHz. The
    semi-implicit wheel update at 2 ms stays within 1.5 % (mean 0.5 %) of a 0.04 ms reference
    on every tested episode's `mean_accel` (tests/test_longitudinal.py).

    ## Rewards

    Per step: the mean longitudinal acceleration over the step divided by g
    (`info["reward_accel"]`), so the return times g·dt is the speed gained; minus
    `action_rate_weight`·‖a_t − a_{t−1}‖² (`info["reward_action_rate"]`, default weight 0).

    ## Starting State

    X = 0, speed drawn from `v_initial`, wheels rolling freely (λ = 0), motor torque 0; the
    first observation is noise-free. The
    surface is drawn from `surface` (weights `surface_weights`); unless `friction_map` is given,
    with probability `patch_probability` a patch of a `patch_surfaces` surface starts
    `patch_start` m ahead of the CG and is `patch_length` m long.

    ## Episode End

    Truncation after `duration` seconds (`duration × policy_frequency` steps: 1500 by default).
    No termination.
    At the last step `info["episode_metrics"]` holds, in physical units:
    `mean_accel` (m/s², over `speed_window` when set, interpolating the crossing times; else
    ΔV/duration), `time_to_target` (s from the window's low to its high speed, NaN if not
    reached or no window), `traction_efficiency` (Σ F_x / Σ μmax N over the driven wheels and
    steps), `peak_slip` (max |λ| of the driven wheels), `oracle_mean_accel` and
    `oracle_time_to_target` of the physical limit, and `limit_ratio = mean_accel /
    oracle_mean_accel`. The limit is a point-mass copy of the car from the same start on the
    same road: every driven wheel delivers min(μmax N, motor torque limit at V/r ÷ r) at every
    instant, with load transfer solved for that force, minus the driving resistance. It does
    not depend on the actions, so it is integrated at reset for the whole episode.

    `info` at every step also holds `dt` and, privileged and labelled so, `oracle_slip_peak`
    (the true peak slip under each driven wheel, used only by the `src_oracle` baseline).

    ## Score

    `SCORE` (`envs.task.Score`, for leaderboards): per episode (mean_accel − m_ref) /
    max(oracle_mean_accel − m_ref, 0.05 m/s²), m_ref the `full_throttle` baseline's mean_accel on
    the same episode: 0 is full throttle, 1 the physical limit above. Full throttle is what the car
    does without slip control; the floor keeps the span finite on motor-limited roads (dry asphalt
    or cobblestone), where full throttle already is the limit. Score `scenario="test"` (held out)
    for generalisation, `default` with seeds from 1000 for the in-distribution test set.

    ## Arguments

    | Keyword | Default | Meaning | Allowed |
    |---|---|---|---|
    | `scenario` | `"default"` | `"default"` (FPEV2-Kanon, random surface and patch, 2–6 m/s start, 3 s) `"tab15"` (E-Runner FWD from 10 m/s on the calibrated track surface, window 10→15 m/s, 2.5 s, 1 kHz) or `"test"` (the held-out test set: Magic-Formula μmax 0.1, 0.15, 0.25, 0.45, 0.7 mixed with wet asphalt, wet cobblestone and snow, a 10–25 m patch of μmax 0.08, 0.3, ice or snow in 70 % of the episodes, 6–9 m/s start) | the listed values |
    | `vehicle` | `"fpev2_kanon"` | preset: `"fpev2_kanon"`, `"e_runner"` | the listed values |
    | `vehicle_params` | `None` | dict overriding `VehicleParams` fields, e.g. `{"mass": 900}` | fields and ranges: README, car parameters |
    | `drive` | preset | `"4wd"`, `"fwd"`, `"rwd"` | `None` or the listed values |
    | `surface` | library mix | surface name, number μmax, or list of them drawn per episode | library names, μmax in [0.01, 2] |
    | `surface_weights` | see above | draw weights for a `surface` list (`None`: uniform) | one ≥ 0 per surface, not all 0 |
    | `friction_map` | `None` | fixed patches `[(x_start, x_end, surface_or_mu), …]` in m along the road (replaces the random patch) | non-empty, non-overlapping, −1000 ≤ x ≤ 1000 m |
    | `patch_probability` | 0.5 | chance of a random low-μ patch per episode | [0, 1] |
    | `patch_surfaces` | wet cobblestone, snow, ice | surfaces of the random patch | as `surface` |
    | `patch_start`, `patch_length` | (3, 15), (3, 10) | m, number or (lo, hi) range | [0, 1000], or a (lo, hi) pair within |
    | `v_initial` | (2, 6) | initial speed in m/s, number or (lo, hi) range | [0, 40], or a (lo, hi) pair within |
    | `duration` | 3.0 | episode length in s | [0.01, 600] |
    | `policy_frequency` | 500 | control rate in Hz (`tab15`: 1000) | integer [10, 10000] |
    | `simulation_frequency` | 500 | physics rate in Hz, a multiple of `policy_frequency` (`tab15`: 1000) | integer [100, 50000] |
    | `speed_window` | `None` | (v_low, v_high) m/s window of `mean_accel` and `time_to_target` | 0 ≤ v_low < v_high ≤ 100 |
    | `speed_noise_std` | 0 | Gaussian noise on measured speeds in m/s | [0, 10] |
    | `accel_noise_std` | 0 | Gaussian noise on the accelerometer in m/s² | [0, 10] |
    | `action_rate_weight` | 0 | weight of the action-rate penalty | [0, 1000] |
    | `action_mode` | `"torque"` | what an action commands: `"torque"` (motor torque / T_max per driven axle) or `"slip_target"` (slip ratio λ* = a·`slip_target_max` per driven axle, tracked by the env's inner SRC loop on the measured speeds; see Action Space) | the listed values |
    | `slip_target_max` | 0.4 | λ* at a = ±1 in `slip_target` mode (covers the library's peak slips 0.015–0.40 and braking) | (0, 0.9) |
    | `slip_control_natural_frequency` | 15.0 | ω_n of the inner SRC loop's double pole in rad/s (`slip_target` mode; the `src` baseline's) | [1, 100] |

    Invalid or unknown keywords raise `ValueError` naming the key and the allowed values. So do
    combinations the physics cannot run: a car whose motors cannot beat its driving resistance at
    a start speed (`v_initial`; e.g. above the motors' top speed), or whose `drag_a` is a
    rolling-resistance coefficient above 0.05 of its mass.

    ## Vectorized environment

    `gym.make_vec("chassis/Traction-v0", num_envs=N, vectorization_mode="vector_entry_point")`
    returns `TractionVectorEnv`: the same batched core with N rows, same-step autoreset
    (`info["final_obs"]`, `info["final_info"]["episode_metrics"]`). Sub-env i reset with seed
    s behaves exactly like this env reset with seed s + i. `agents.vec_env.SB3VecEnv` adapts it
    for stable-baselines3.

    ## Version History

    * v0: initial version.
    """

    make_task = staticmethod(make_task)
    car = public_data("car", CAR_DOC)


class TractionVectorEnv(TaskVectorEnv):
    """Native batched Traction-v0 (see `TractionEnv` for the task). Same-step autoreset."""

    make_task = staticmethod(make_task)
    car = public_data("car", CAR_DOC)
