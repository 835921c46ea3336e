"""chassis/PreviewSuspension-v0: semi-active front-axle damping of a tractor with LiDAR preview."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from gymnasium import spaces

from envs.batched import TaskEnv, TaskVectorEnv
from envs.config import Validator, check_memory, check_rates, choice, fields, number, number_or_range, resolve_config
from envs.core import rng
from envs.core.batch import BatchState, batch_field
from envs.core.control.filters import LeakyIntegrator
from envs.core.plants.halfcar import (
    TRACTOR_BOUNDS,
    TRACTOR_INTEGER_FIELDS,
    GasSpring,
    HalfCarState,
    TractorParams,
    ValveParams,
    ValveState,
    body_mass_matrix,
    command_for_damping,
    current_for_damping,
    current_from_command,
    damping_from_current,
    explicit_step_limits,
    gas_spring,
    halfcar_forces,
    halfcar_step,
    semi_active_damping,
    tractor_problems,
    valve_response,
)
from envs.core.roads.profiles import add_bumps, bump_spans, preview_scan, profile_at, random_profiles, taper
from envs.core.roads.sensing import ROUGHNESS_LENGTH, BumpDetector, RoughnessIndex
from envs.core.vehicles.presets import TRACTOR_PROTO
from envs.task import Block, ObservationLayout, Score, StagedTask, public_data

#: Surfaces of Lee-thesis Table 10 as ISO 8608 profiles (G_d(n0) [m³], waviness w = 2),
#: G_d(n0) calibrated so that the passive tractor at 8 km/h gives Table 10's RMS body
#: accelerations (tools/calibrate_surfaces.py; docs/calibration.md): classes A, A, A, B, C.
SURFACES: dict[str, tuple[float, float]] = {
    "pave": (1.5e-6, 2.0),
    "bush": (2.73e-6, 2.0),
    "offroad": (1.97e-5, 2.0),
    "grass": (4.71e-5, 2.0),
    "pebble": (1.35e-4, 2.0),
}
SURFACE_NAMES = tuple(SURFACES)
#: Road grid spacing [m] and harmonic band [cycle/m]: wavelengths 0.2 m … 100 m (shorter ones
#: are swallowed by the tire's contact patch).
ROAD_DX = 0.05
ROAD_BAND = (0.01, 5.0)
#: The tractor starts with its rear axle this far onto the road; the profile fades in over
#: TAPER metres from the front axle's start.
START_MARGIN, TAPER = 1.0, 2.0
MAX_BUMPS = 8
#: Shortest preview window [m]: the scan's RANSAC ground line and bump search need a stretch of road.
PREVIEW_SPAN_MIN = 0.5
#: Shortest road stretch per bump [m]: more than the preview window plus a bump's length.
BUMP_SPACING = 10.0
#: Observation scales: body and axle accelerations [m/s²], pitch rate [rad/s], deflection rate
#: [m/s], speed [m/s] (40 km/h), scan heights [m].
ACCEL_SCALE, PITCH_RATE_SCALE, DEFLECTION_RATE_SCALE, AXLE_ACCEL_SCALE = 2.0, 0.5, 0.5, 20.0
SPEED_SCALE, PREVIEW_SCALE = 40.0 / 3.6, 0.1
#: Sensing features (`sensing_features=True`): scales of the roughness index [m], the time
#: to the next detected bump crest [s] (and its value when none is ahead) and the body
#: velocity [m/s] from a leaky integral (time constant [s]) of the body accelerometer.
ROUGHNESS_SCALE, BUMP_TIME_SCALE, BODY_VELOCITY_SCALE, VELOCITY_LEAK_TIME = 0.005, 2.0, 0.2, 2.0
METRICS = (
    "rms_body_accel",
    "rms_tire_force_dyn",
    "rms_cg_accel",
    "rms_axle_disp",
    "max_deflection",
    "endstop_hits",
    "improvement_body_accel_pct",
    "improvement_tire_force_pct",
    "passive_rms_body_accel",
    "passive_rms_tire_force_dyn",
    "max_damper_power",
)
#: What an action a ∈ [−1, 1] commands (keyword `action_mode`): "current", the valve current (the default
#: and the baselines' mode), or "damping_force", the damper's force on the body F* = a · `damping_force_max`,
#: which the env turns into a valve command through the semi-active baselines' conversion.
ACTION_MODES = ("current", "damping_force")
#: Default `damping_force_max` [N]: c_max (3e4 N s/m) at the deflection rate's observation scale (0.5 m/s).
#: It covers the largest force skyhook asks for, c_sky |v_b|, on every scenario (32 episodes from seed
#: 1000: 2.4 kN on `default`, 11.9 kN on `test`, 13.7 kN on `field`), so the skyhook force is never cut,
#: and it is about the 99th percentile of the most the valve can give on `test`, c_max |ṡ| (14 kN).
DAMPING_FORCE_MAX = 1.5e4
#: Upper end of `damping_force_max` [N]: the largest `damping_max` (2e5 N s/m) at the observation's
#: deflection-rate bound (2.5 m/s); no damper of the keyword ranges gives more.
DAMPING_FORCE_LIMIT = 5e5
#: The keywords that set what an action means: an agent is scored on an env built with the values it
#: was trained with (`envs.observation_keywords` reads them).
ACTION_KEYWORDS = ("action_mode", "damping_force_max")
#: Memory of a sub-env's road per grid point [bytes]: the heights, and at reset the phases,
#: amplitudes, complex spectrum and inverse FFT that draw them (≈ 6 float64 arrays).
ROAD_BYTES_PER_POINT = 6 * 8
#: Memory of a sub-env per physics substep of a control step [bytes]: the (2, K) substep
#: buffers of six signals and the step's road lookup (times, positions, heights, slopes, rates).
SUBSTEP_BYTES = 11 * 2 * 8

#: The observation. K = `preview_points` scan heights at the distances d (`preview_window`); F = 1
#: with `sensing_features=True`, else 0 (the four feature blocks are left out); s_max = the
#: suspension's `travel` (`tractor_params`, 0.055 m); T_lidar = the LiDAR period 1/`lidar_frequency`
#: (1/15 s). d, the scan distances, are set by `preview_window` (and `preview_points`): neither a width
#: nor a scale, the window is an extra keyword, so an agent is scored with the window it trained with.
OBSERVATION = ObservationLayout(
    (
        Block("body_accel", "body vertical acceleration above the front axle", "m/s²", ACCEL_SCALE, 5.0),
        Block("pitch_rate", "pitch rate", "rad/s", PITCH_RATE_SCALE, 5.0),
        Block("deflection", "front suspension deflection (compression +)", "m", "s_max", 2.0),
        Block("deflection_rate", "deflection rate", "m/s", DEFLECTION_RATE_SCALE, 5.0),
        Block("axle_accel", "front axle vertical acceleration", "m/s²", AXLE_ACCEL_SCALE, 5.0),
        Block("speed", "driving speed V (scaled by 40 km/h)", "m/s", SPEED_SCALE, 1.0),
        Block("previous_action", "previous (clipped) action", "–", 1.0, 1.0),
        Block("scan_age", "age of the latest LiDAR scan", "s", "T_lidar", 1.0),
        Block(
            "scan",
            "latest scan: road heights at d, relative to the road under the front axle",
            "m",
            PREVIEW_SCALE,
            5.0,
            "K",
        ),
        Block(
            "roughness",
            "LiDAR roughness index (`RoughnessIndex`, 5 m forgetting; 0 until defined)",
            "m",
            ROUGHNESS_SCALE,
            5.0,
            "F",
        ),
        Block("bump_ahead", "bump flag: a bump crest detected (`BumpDetector`) and still ahead", "–", 1.0, 1.0, "F"),
        Block(
            "time_to_bump",
            "time until that crest reaches the front axle, capped at 2 s (2 s when none)",
            "s",
            BUMP_TIME_SCALE,
            1.0,
            "F",
        ),
        Block(
            "body_velocity",
            "body vertical velocity: leaky (2 s) integral of the body accelerometer",
            "m/s",
            BODY_VELOCITY_SCALE,
            5.0,
            "F",
        ),
    ),
    sizes={
        "F": ("sensing_features",),
        "K": ("preview_points",),
        "s_max": ("tractor_params",),
        "T_lidar": ("lidar_frequency",),
    },
    extra_keywords=("preview_window",),
)


def default_config() -> dict[str, Any]:
    """Every keyword of PreviewSuspension-v0 with its default (the `default` scenario)."""
    valve = ValveParams()
    return {
        "scenario": "default",
        "surface": "random",
        "speed_kmh": 8.0,
        "bumps": 0,
        "bump_height": (0.04, 0.08),
        "bump_length": (0.4, 0.8),
        "duration": 20.0,
        "preview_window": (0.5, 5.0),
        "preview_points": 32,
        "lidar_noise": 0.003,
        "lidar_frequency": 15.0,
        "accel_noise_std": 0.0,
        "sensing_features": False,
        "spring_model": "gas",
        "tractor_params": None,
        "valve_time_constant": valve.time_constant,
        "valve_hysteresis": valve.hysteresis,
        "valve_threshold": valve.threshold,
        "damping_min": valve.damping_min,
        "damping_max": valve.damping_max,
        "comfort_weight": 1.0,
        "holding_weight": 1.0,
        "travel_weight": 0.1,
        "endstop_weight": 1.0,
        "reward_relative_to_passive": False,
        "action_mode": "current",
        "damping_force_max": DAMPING_FORCE_MAX,
        "policy_frequency": 50,
        "simulation_frequency": 1000,
    }


SCENARIOS: dict[str, dict[str, Any]] = {
    "default": {},
    # Field work: any surface at 3–15 km/h, with speed bumps.
    "field": {"speed_kmh": (3.0, 15.0), "bumps": 2},
    # Lee-thesis Table 8: a paved road with bumps (the detection test drives it at 3, 5, 10 km/h).
    "bumps": {"surface": "pave", "bumps": 3, "speed_kmh": 5.0},
    # Road transport at up to 40 km/h on pavement.
    "transport": {"surface": "pave", "speed_kmh": (20.0, 40.0), "bumps": 1},
    # Held-out test distribution (train on `default`): any surface at 10–16 km/h (default: 8) with
    # two speed bumps (default: none). The faster drive moves each surface's road spectrum up in
    # frequency (f = V/wavelength), towards the 7 Hz wheel hop and away from the 1.4–2.1 Hz body
    # modes, and a bump's input (V/0.6 m ≈ 4.6–7.4 Hz) lies above the body modes, where
    # Lee's bump control softens the damper. Tractor, valve, LiDAR and rates as in `default`.
    "test": {"speed_kmh": (10.0, 16.0), "bumps": 2},
}

#: The leaderboard's per-episode score (envs.task.Score): improvement_body_accel_pct / 100, 0 = the passive twin
#: built into the metric, 1 = no body acceleration at all (an unreachable bound).
SCORE = Score(
    "improvement_body_accel_pct",
    None,
    100.0,
    floor=1.0,
    why="The metric is already relative to the passive twin on the same road (0 %), and 100 % would be a body "
    "without acceleration, a bound no damper that only dissipates reaches, so scores stay small (skyhook about "
    "0.09 on default).",
)


def tractor_field_validators() -> dict[str, Validator]:
    """A validator per overridable TractorParams field, from its physical range (TRACTOR_BOUNDS)."""
    integer = TRACTOR_INTEGER_FIELDS
    return {name: number(low, high, integer=name in integer) for name, (low, high) in TRACTOR_BOUNDS.items()}


#: Physical ranges of the keywords: a tractor's road speeds, speed bumps, the LiDAR's range
#: and rates, MEMS accelerometers, proportional damping valves (Table 2's class) and the
#: control and physics rates of a semi-active suspension.
VALIDATORS = {
    "scenario": choice(tuple(SCENARIOS)),
    "surface": choice(("random",) + SURFACE_NAMES),
    "speed_kmh": number_or_range(1.0, 40.0),  # field work to road transport
    "bumps": number(0, MAX_BUMPS, integer=True),
    "bump_height": number_or_range(0.005, 0.15),
    "bump_length": number_or_range(0.2, 2.0),
    "duration": number(1.0, 120.0),
    "preview_window": number_or_range(0.0, 8.0),  # the TiM551's 8 m range
    "preview_points": number(2, 128, integer=True),
    "lidar_noise": number(0.0, 0.05),
    "lidar_frequency": number(1.0, 50.0),
    "accel_noise_std": number(0.0, 1.0),  # ≥ 3× the roughest surface's RMS body acceleration
    "sensing_features": choice((False, True)),
    "spring_model": choice(("gas", "linear")),
    "tractor_params": fields("TractorParams", tractor_field_validators()),
    "valve_time_constant": number(1e-3, 0.5),
    "valve_hysteresis": number(0.0, 0.5),
    "valve_threshold": number(0.0, 1.4),  # below the 1.5 A full current
    "damping_min": number(0.0, 1e5),
    "damping_max": number(1e3, 2e5),
    "comfort_weight": number(0.0, 100.0),
    "holding_weight": number(0.0, 100.0),
    "travel_weight": number(0.0, 100.0),
    "endstop_weight": number(0.0, 100.0),
    "reward_relative_to_passive": choice((False, True)),
    "action_mode": choice(ACTION_MODES),
    "damping_force_max": number(0.0, DAMPING_FORCE_LIMIT, low_open=True),  # a force [N] the damper can give
    "policy_frequency": number(10, 1000, integer=True),  # a valve command every 0.1 s … 1 ms
    "simulation_frequency": number(100, 20000, integer=True),
}


def make_config(kwargs: dict[str, Any]) -> dict[str, Any]:
    """Validated configuration of PreviewSuspension-v0 (defaults ← scenario ← kwargs)."""
    name = "PreviewSuspension-v0"
    config = resolve_config(name, default_config(), VALIDATORS, SCENARIOS, kwargs)
    check_rates(name, config)
    low, high = config["preview_window"]
    if high - low < PREVIEW_SPAN_MIN:  # a ground line fitted to a shorter window is no road
        raise ValueError(
            f"{name}: preview_window={config['preview_window']} is invalid: expected (near, far) with "
            f"far - near >= {PREVIEW_SPAN_MIN} m"
        )
    if config["damping_min"] >= config["damping_max"]:
        raise ValueError(
            f"{name}: damping_min={config['damping_min']} is invalid: expected below "
            f"damping_max={config['damping_max']}"
        )
    substeps = config["simulation_frequency"] // config["policy_frequency"]
    if substeps > 1000:  # the step buffers hold every substep
        raise ValueError(
            f"{name}: simulation_frequency={config['simulation_frequency']} is invalid with policy_frequency="
            f"{config['policy_frequency']}: expected at most 1000 physics substeps per control step (got {substeps})"
        )
    return config


def build_tractor(config: dict[str, Any]) -> tuple[TractorParams, ValveParams]:
    """The tractor (preset plus `tractor_params` overrides, `spring_model`) and the valve."""
    overrides = dict(config["tractor_params"] or {})
    for key in TRACTOR_INTEGER_FIELDS:
        if key in overrides:
            overrides[key] = int(overrides[key])
    tractor = replace(TRACTOR_PROTO, spring_model=config["spring_model"], **overrides)
    valve = ValveParams(
        threshold=config["valve_threshold"],
        hysteresis=config["valve_hysteresis"],
        time_constant=config["valve_time_constant"],
        damping_min=config["damping_min"],
        damping_max=config["damping_max"],
    )
    return tractor, valve


def check_tractor(tractor: TractorParams, valve: ValveParams, config: dict[str, Any]) -> None:
    """Refuse a tractor the model cannot represent (`tractor_problems`), settings the explicit
    physics cannot integrate stably (the stiffest mode, the suspension on its end-stop buffer,
    or the most damped one too fast for the substep), and a passive reference the valve
    cannot produce."""
    name = "PreviewSuspension-v0"
    problems = tractor_problems(tractor)
    if problems:
        raise ValueError(f"{name}: tractor_params={config['tractor_params']} is invalid: " + "; ".join(problems))
    stiff, damped = explicit_step_limits(tractor, valve, 1.0 / config["simulation_frequency"])
    if stiff > 0.5 or damped > 1.0:
        raise ValueError(
            f"{name}: simulation_frequency={config['simulation_frequency']} is invalid for these tractor_params and "
            f"damping_max={valve.damping_max}: the stiffest mode needs ω·dt ≤ 0.5, the most damped c·dt/m ≤ 1 "
            f"(got {stiff:.2f}, {damped:.2f}); raise simulation_frequency"
        )
    if not valve.damping_min <= tractor.passive_damping <= valve.damping_max:
        raise ValueError(
            f"{name}: tractor_params passive_damping={tractor.passive_damping} is invalid: expected within the "
            f"valve's range [damping_min={valve.damping_min}, damping_max={valve.damping_max}]"
        )


def check_buffers(tractor: TractorParams, config: dict[str, Any], num_envs: int) -> int:
    """The road grid's length (points); refuses roads and step buffers that would not fit
    in memory before they are allocated (`check_memory`)."""
    start = START_MARGIN + tractor.wheelbase
    road_length = start + config["speed_kmh"][1] / 3.6 * config["duration"] + config["preview_window"][1] + 2.0
    grid = int(np.ceil(road_length / ROAD_DX / 2)) * 2
    substeps = config["simulation_frequency"] // config["policy_frequency"]
    row_bytes = grid * ROAD_BYTES_PER_POINT + substeps * SUBSTEP_BYTES
    keys = ("duration", "speed_kmh", "preview_window", "tractor_params", "simulation_frequency", "policy_frequency")
    check_memory("PreviewSuspension-v0", keys, row_bytes, num_envs)
    return grid


class SuspensionTractor:
    """Public data of the tractor a controller may read (its engineer knows them)."""

    def __init__(self, tractor: TractorParams, valve: ValveParams, distances: np.ndarray, scan_period: float):
        self.params = tractor
        self.valve = valve
        self.preview_distances = distances
        self.scan_period = scan_period


@dataclass
class SubstepSignals(BatchState):
    """The last physics substep's signals of both columns (controlled tractor, passive twin):
    what the sensors read at the end of a control step."""

    body_accel: np.ndarray = batch_field((2,))
    axle_accel: np.ndarray = batch_field((2,))
    compression: np.ndarray = batch_field((2,))
    compression_rate: np.ndarray = batch_field((2,))
    front_tire: np.ndarray = batch_field((2,))

    def hold(self, samples: dict[str, np.ndarray]) -> None:
        """Keep the last substep of each signal's samples (N, 2, K)."""
        for field in dataclasses.fields(self):
            getattr(self, field.name)[:] = samples[field.name][..., -1]


@dataclass
class Episode(BatchState):
    """Per-episode state besides the tractors': the LiDAR scans taken so far, when the detected
    bump crest reaches the front axle [s] (sensing features), and the metrics' sums and peaks
    over the substeps (both columns: controlled tractor, passive twin)."""

    scan_index: np.ndarray = batch_field(dtype=np.int64)
    crest_time: np.ndarray = batch_field(fill=np.nan)
    accel_sq: np.ndarray = batch_field((2,))
    cg_accel_sq: np.ndarray = batch_field((2,))
    tire_sq: np.ndarray = batch_field((2,))
    deflection_sq: np.ndarray = batch_field((2,))
    max_deflection: np.ndarray = batch_field((2,))
    hits: np.ndarray = batch_field((2,))
    in_stop: np.ndarray = batch_field((2,), fill=False, dtype=bool)
    max_power: np.ndarray = batch_field(fill=-np.inf)


@dataclass(frozen=True)
class StepRecord:
    """One control period of both columns: the substep samples (N, 2, K) by signal, the front
    tire's dynamic force [N] and the end-stop contacts per substep, and the valve's damping
    c (N, K) of the controlled tractor."""

    samples: dict[str, np.ndarray]
    tire_dyn: np.ndarray
    contact: np.ndarray
    damping: np.ndarray


class PreviewSuspensionTask(StagedTask):
    """Batched task logic of PreviewSuspension-v0; the single env is a batch of one.

    Physics rows are (N, 2): column 0 is the controlled tractor, column 1 its passive twin
    (fixed damping `passive_damping`) on the same road, for the improvement metrics."""

    #: Spacing [m] of the road grid `heights` (the renderer samples the road with it).
    road_dx = ROAD_DX

    def __init__(self, num_envs: int, config: dict[str, Any]):
        self.num_envs = num_envs
        self.config = config
        self.tractor_params, self.valve = build_tractor(config)
        check_tractor(self.tractor_params, self.valve, config)
        self.grid = check_buffers(self.tractor_params, config, num_envs)
        self.gas: GasSpring | None = gas_spring(self.tractor_params) if config["spring_model"] == "gas" else None
        self.mass_inverse = np.linalg.inv(body_mass_matrix(self.tractor_params))
        self.dt = 1.0 / config["policy_frequency"]
        self.n_substeps = config["simulation_frequency"] // config["policy_frequency"]
        self.sub_dt = self.dt / self.n_substeps
        self.scan_period = 1.0 / config["lidar_frequency"]
        self.distances = np.linspace(*config["preview_window"], config["preview_points"])
        self.tractor = SuspensionTractor(self.tractor_params, self.valve, self.distances, self.scan_period)
        self.start = START_MARGIN + self.tractor_params.wheelbase  # front axle's start on the road [m]
        self.max_steps = max(int(round(config["duration"] / self.dt)), 1)
        n = num_envs
        self.heights = np.zeros((n, self.grid))
        self.speed = np.ones(n)
        self.surface = np.zeros(n, dtype=np.int64)
        self.bump_start = np.full((n, MAX_BUMPS), -np.inf)
        self.bump_end = np.full((n, MAX_BUMPS), -np.inf)
        self.state = HalfCarState.zeros((n, 2))
        self.valve_state = ValveState.zeros(n)
        self.damping = np.full((n, 2), self.tractor_params.passive_damping)
        self.streams = rng.seed_states(np.arange(n))
        self.steps = np.zeros(n, dtype=np.int64)
        self.scan = np.zeros((n, config["preview_points"]))
        self.previous_action = np.zeros((n, 1))
        self.last = SubstepSignals.zeros(n)
        self.episode = Episode.zeros(n)
        buffered = ("body_accel", "heave_accel", "axle_accel", "compression", "compression_rate", "front_tire")
        # Substep samples (N, 2, K): reduced along the contiguous last axis, so a row's sums
        # are the same in a batch of one and of N (the vector-equals-single contract).
        self.buffers = {key: np.zeros((n, 2, self.n_substeps)) for key in buffered}
        self.wheel_offset = np.array([0.0, -self.tractor_params.wheelbase])
        self.dt_column = np.full(n, self.dt)
        self.features = config["sensing_features"]
        if self.features:
            self.roughness = RoughnessIndex(self.distances, ROUGHNESS_LENGTH, config["lidar_noise"])
            self.roughness.reset(n)
            self.detector = BumpDetector()
            self.body_velocity = LeakyIntegrator(self.dt, VELOCITY_LEAK_TIME)
            self.body_velocity.reset(n)
        self.observation_layout = OBSERVATION.resolve(
            F=int(self.features),
            K=config["preview_points"],
            s_max=self.tractor_params.travel,
            T_lidar=self.scan_period,
        )
        self.obs = self.observation_layout.zeros(n)
        self.single_action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.single_observation_space = self.observation_layout.space()
        self.primary_metric = SCORE.primary
        self.force_mode = config["action_mode"] == "damping_force"
        self.damping_force_max = config["damping_force_max"]
        self.rate_column = self.observation_layout.slice("deflection_rate").start
        self.passive_current = float(current_for_damping(np.array(self.tractor_params.passive_damping), self.valve))
        # The twin's damping is what the valve gives at the passive current (equal to
        # passive_damping up to rounding): a controller commanding it matches the twin exactly.
        self.passive_twin_damping = float(damping_from_current(np.array(self.passive_current), self.valve))

    # ---------------------------------------------------------------- reset
    def reset(self, index: np.ndarray) -> None:
        """Draw new episodes (surface, speed, road, bumps) for rows `index`; start at rest."""
        cfg = self.config
        phases_count = self.grid // 2 + 1
        self.streams[index], u = rng.uniform(self.streams[index], 2 + 3 * MAX_BUMPS + phases_count)
        if cfg["surface"] == "random":
            self.surface[index] = np.minimum((u[:, 0] * len(SURFACE_NAMES)).astype(np.int64), len(SURFACE_NAMES) - 1)
        else:
            self.surface[index] = SURFACE_NAMES.index(cfg["surface"])
        self.speed[index] = rng.draw(cfg["speed_kmh"], u[:, 1]) / 3.6
        g0, waviness = np.array([SURFACES[name] for name in SURFACE_NAMES])[self.surface[index]].T
        heights = random_profiles(u[:, 2 + 3 * MAX_BUMPS :], g0, waviness, ROAD_DX, ROAD_BAND)
        taper(heights, ROAD_DX, self.start, TAPER)
        centers, height, length = self._draw_bumps(index, u[:, 2 : 2 + 3 * MAX_BUMPS].reshape(-1, MAX_BUMPS, 3))
        add_bumps(heights, ROAD_DX, centers, height, length)
        self.heights[index] = heights
        self.bump_start[index], self.bump_end[index] = bump_spans(centers, height, length)
        for array in self.state.arrays():
            array[index] = 0.0
        self.valve_state.lagged[index] = self.passive_current
        self.valve_state.effective[index] = self.passive_current
        self.damping[index] = self.passive_twin_damping
        self.steps[index] = 0
        if self.force_mode:  # at rest the damper gives no force, whatever its damping
            self.previous_action[index] = 0.0
        else:
            self.previous_action[index] = command_for_damping(np.array(self.tractor_params.passive_damping), self.valve)
        self.last.clear(index)
        self.episode.clear(index)
        if self.features:
            self.roughness.clear(index)
            self.body_velocity.clear(index)
        self.observe(index, None)

    def _draw_bumps(self, index: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Bump centres, heights, lengths (n, MAX_BUMPS): up to `bumps` of them, one per
        equal stretch of the front axle's travel (placed in its middle half), beyond the
        preview's reach at the start. Stretches are at least BUMP_SPACING long, so fewer
        bumps fit a short drive (one bump in the preview window at a time)."""
        cfg = self.config
        first = self.start + cfg["preview_window"][1] + 3.0
        last = self.start + self.speed[index] * cfg["duration"] - 3.0
        span = np.maximum(last - first, 0.0)[:, None]
        count = np.minimum(cfg["bumps"], np.floor(span / BUMP_SPACING))
        stretch = span / np.maximum(count, 1)
        slot = np.arange(MAX_BUMPS)[None, :]
        centers = first + stretch * (slot + 0.25 + 0.5 * u[..., 0])
        used = slot < count
        height = np.where(used, rng.draw(cfg["bump_height"], u[..., 1]), 0.0)
        length = rng.draw(cfg["bump_length"], u[..., 2])
        return centers, height, length

    # ---------------------------------------------------------------- step stages
    def front_position(self, index: Any = slice(None), time: np.ndarray | None = None) -> np.ndarray:
        """Road position of the front axle [m] at `time` (default: now) for rows `index`."""
        t = self.steps[index] * self.dt if time is None else time
        return self.start + self.speed[index] * t

    def advance(self, action: np.ndarray) -> StepRecord:
        """Valve command (the action, or the force mode's conversion) → damping over the substeps; both
        tractors over the road under their axles."""
        tractor, k_sub = self.tractor_params, self.n_substeps
        command = self.command_for_force(action[:, 0]) if self.force_mode else action[:, 0]
        current = current_from_command(command, self.valve)
        damping = valve_response(self.valve_state, current, self.valve, self.sub_dt, k_sub)
        # Road under both axles for every substep in one lookup: (N, 2, K) flattened.
        times = self.steps[:, None] * self.dt + self.sub_dt * np.arange(k_sub)
        x = (self.start + self.speed[:, None] * times)[:, None, :] + self.wheel_offset[None, :, None]
        z, slope = profile_at(self.heights, ROAD_DX, x.reshape(self.num_envs, -1))
        z = z.reshape(x.shape)
        rate = slope.reshape(x.shape) * self.speed[:, None, None]
        buffers = self.buffers
        for k in range(k_sub):
            self.damping[:, 0] = damping[:, k]
            f = halfcar_forces(
                self.state,
                self.damping,
                z[:, :1, k],
                rate[:, :1, k],
                z[:, 1:, k],
                rate[:, 1:, k],
                tractor,
                self.gas,
                self.mass_inverse,
            )
            halfcar_step(self.state, f, self.sub_dt)
            for key, buffer in buffers.items():
                buffer[:, :, k] = getattr(f, key)
        self.previous_action[:] = action
        self.last.hold(buffers)
        tire_dyn = buffers["front_tire"] - tractor.front_tire_load
        return StepRecord(buffers, tire_dyn, np.abs(buffers["compression"]) > tractor.travel, damping)

    def command_for_force(self, action: np.ndarray) -> np.ndarray:
        """The valve command for the damper force F* = a · damping_force_max on the body (up +, c ṡ) at the
        measured deflection rate ṡ, read from the current observation as a baseline decodes it (float32
        rounding and clipping included): what the policy saw is what the conversion uses. c* = F*/ṡ
        where the damper can give it, clipped to [c_min, c_max] (`semi_active_damping`: a force it cannot
        give → the nearest it can: c_min for the wrong sign, c_max for too much), then the inverse valve
        map: the semi-active baselines' conversion, so the valve's lag and hysteresis stay the plant's."""
        rate = np.asarray(self.obs[:, self.rate_column], dtype=np.float64) * DEFLECTION_RATE_SCALE
        return command_for_damping(semi_active_damping(action * self.damping_force_max, rate, self.valve), self.valve)

    def costs(self, record: StepRecord, column: int) -> dict[str, np.ndarray]:
        """The weighted costs (≥ 0) of one column (0: controlled tractor, 1: passive twin), by
        reward term: means over the step's substeps."""
        cfg, tractor, b = self.config, self.tractor_params, record.samples
        return {
            "reward_comfort": cfg["comfort_weight"] * np.mean(b["body_accel"][:, column] ** 2, axis=-1),
            "reward_road_holding": cfg["holding_weight"]
            * np.mean((record.tire_dyn[:, column] / tractor.front_tire_load) ** 2, axis=-1),
            "reward_travel": cfg["travel_weight"]
            * np.mean((b["compression"][:, column] / tractor.travel) ** 2, axis=-1),
            "reward_endstop": cfg["endstop_weight"] * np.mean(record.contact[:, column], axis=-1),
        }

    def reward_terms(self, action: np.ndarray, record: StepRecord) -> dict[str, np.ndarray]:
        """The reward terms: the controlled tractor's negated costs, or with
        `reward_relative_to_passive` the passive twin's cost minus the tractor's, over the
        comfort scale `passive_scale` (the only place the twin enters what an agent is given)."""
        own = self.costs(record, 0)
        if not self.config["reward_relative_to_passive"]:
            return {key: -cost for key, cost in own.items()}
        twin, scale = self.costs(record, 1), self.passive_scale(record)
        return {key: (twin[key] - cost) / scale for key, cost in own.items()}

    def passive_scale(self, record: StepRecord) -> np.ndarray:
        """comfort_weight × the passive twin's mean a_body² over the episode's substeps so far
        (this step's included; the sums are accumulated after the reward) + 1e-6: a per-road scale."""
        twin_sq = self.episode.accel_sq[:, 1] + np.sum(record.samples["body_accel"][:, 1] ** 2, axis=-1)
        return self.config["comfort_weight"] * twin_sq / (self.steps * self.n_substeps) + 1e-6

    def accumulate(self, record: StepRecord) -> None:
        """Statistics of the step's substeps, both columns (the metrics' sums and peaks)."""
        b, e, contact = record.samples, self.episode, record.contact
        e.accel_sq += np.sum(b["body_accel"] ** 2, axis=-1)
        e.cg_accel_sq += np.sum(b["heave_accel"] ** 2, axis=-1)
        e.tire_sq += np.sum(record.tire_dyn**2, axis=-1)
        e.deflection_sq += np.sum(b["compression"] ** 2, axis=-1)
        np.maximum(e.max_deflection, np.abs(b["compression"]).max(axis=-1), out=e.max_deflection)
        before = np.concatenate([e.in_stop[..., None], contact[..., :-1]], axis=-1)
        e.hits += (contact & ~before).sum(axis=-1)
        e.in_stop[:] = contact[..., -1]
        # Damper power input c·ṡ·(−ṡ): never positive for c ≥ 0 (checked by the tests).
        power = -record.damping * b["compression_rate"][:, 0] ** 2
        np.maximum(e.max_power, power.max(axis=-1), out=e.max_power)

    def _latest_tick(self, index: Any = slice(None)) -> np.ndarray:
        """Index of the latest LiDAR tick (k/lidar_frequency) at or before now."""
        return np.floor(self.steps[index] * self.dt / self.scan_period + 1e-9).astype(np.int64)

    def _take_scans(self, index: np.ndarray) -> None:
        """The latest LiDAR scan of rows `index`, taken at its tick's instant, with noise."""
        if index.size == 0:
            return
        tick = self._latest_tick(index)
        t = tick * self.scan_period
        x_front = self.front_position(index, t)
        scan = preview_scan(self.heights[index], ROAD_DX, x_front, self.distances)
        if self.config["lidar_noise"] > 0:
            self.streams[index], z = rng.normal(self.streams[index], self.scan.shape[1])
            scan = scan + self.config["lidar_noise"] * z
        self.scan[index] = scan
        scan_index = self.episode.scan_index
        previous = scan_index[index] - 1
        scan_index[index] = tick + 1
        if self.features:
            self._sense_scans(index, tick, previous)

    def observe(self, index: Any, record: StepRecord | None) -> None:
        """Sensors → observation rows `index` (the controlled tractor): the LiDAR scans due by now
        (at reset, record None: the first), then the sensors; after a step the features'
        integrator advances."""
        rows = np.arange(self.num_envs)[index]
        self._take_scans(rows[self._latest_tick(rows) >= self.episode.scan_index[rows]])
        last = self.last
        accel = last.body_accel[index, 0]
        if self.config["accel_noise_std"] > 0:
            self.streams[rows], z = rng.normal(self.streams[rows], 2)
            accel = accel + self.config["accel_noise_std"] * z[:, 0]
            axle_accel = last.axle_accel[index, 0] + self.config["accel_noise_std"] * z[:, 1]
        else:
            axle_accel = last.axle_accel[index, 0]
        scan_time = (self.episode.scan_index[index] - 1) * self.scan_period
        features = self._features(index, accel, integrate=record is not None) if self.features else {}
        self.observation_layout.write(
            self.obs,
            index,
            body_accel=accel,
            pitch_rate=self.state.pitch_rate[index, 0],
            deflection=last.compression[index, 0],
            deflection_rate=last.compression_rate[index, 0],
            axle_accel=axle_accel,
            speed=self.speed[index],
            previous_action=self.previous_action[index, 0],
            scan_age=self.steps[index] * self.dt - scan_time,
            scan=self.scan[index],
            **features,
        )

    def _features(self, index: Any, accel: np.ndarray, integrate: bool) -> dict[str, np.ndarray]:
        """The optional sensing features (`sensing_features=True`): roughness index, bump
        flag and time to the detected crest, and the body velocity from the accelerometer."""
        now = self.steps[index] * self.dt
        rows = np.arange(self.num_envs)[index]
        velocity = self.body_velocity.update(accel, rows) if integrate else self.body_velocity.value[rows]
        to_crest = self.episode.crest_time[index] - now
        ahead = to_crest > 0  # NaN (no bump seen) compares False
        return {
            "roughness": np.nan_to_num(self.roughness.index[index], nan=0.0),
            "bump_ahead": ahead,
            "time_to_bump": np.where(ahead, np.minimum(to_crest, BUMP_TIME_SCALE), BUMP_TIME_SCALE),
            "body_velocity": velocity,
        }

    def _sense_scans(self, index: np.ndarray, ticks: np.ndarray, previous: np.ndarray) -> None:
        """Roughness index and bump detection on the new scans of rows `index` (features)."""
        travel = self.speed[index] * self.scan_period * (ticks - previous)
        self.roughness.update(index, self.scan[index], travel)
        seen, crest = self.detector.detect(self.distances, self.scan[index])
        crest_time = ticks * self.scan_period + crest / self.speed[index]
        self.episode.crest_time[index] = np.where(seen, crest_time, self.episode.crest_time[index])

    def step_info(self) -> dict[str, np.ndarray]:
        """Per-step info: the control period."""
        return {"dt": self.dt_column.copy()}

    # ---------------------------------------------------------------- metrics
    def episode_metrics(self, index: np.ndarray) -> dict[str, np.ndarray]:
        """Reward-independent metrics (SI units) of rows `index`; column 1 is the passive twin."""
        count = np.maximum(self.steps[index], 1)[:, None] * self.n_substeps
        e = self.episode.take(index)
        accel = np.sqrt(e.accel_sq / count)
        tire = np.sqrt(e.tire_sq / count)
        return {
            "rms_body_accel": accel[:, 0],
            "rms_tire_force_dyn": tire[:, 0],
            "rms_cg_accel": np.sqrt(e.cg_accel_sq[:, 0] / count[:, 0]),
            "rms_axle_disp": np.sqrt(e.deflection_sq[:, 0] / count[:, 0]),
            "max_deflection": e.max_deflection[:, 0],
            "endstop_hits": e.hits[:, 0],
            "improvement_body_accel_pct": 100.0 * (1.0 - accel[:, 0] / accel[:, 1]),
            "improvement_tire_force_pct": 100.0 * (1.0 - tire[:, 0] / tire[:, 1]),
            "passive_rms_body_accel": accel[:, 1],
            "passive_rms_tire_force_dyn": tire[:, 1],
            "max_damper_power": e.max_power,
        }

    def trace_signals(self) -> dict[str, np.ndarray]:
        """True physical signals of the controlled tractor for plots: not seen by controllers."""
        x = self.front_position()
        z, _ = profile_at(self.heights, ROAD_DX, x[:, None])
        return {
            "time": self.steps * self.dt,
            "road_height": z[:, 0],
            "body_accel": self.last.body_accel[:, 0].copy(),
            "passive_body_accel": self.last.body_accel[:, 1].copy(),
            "deflection": self.last.compression[:, 0].copy(),
            "damping": self.damping[:, 0].copy(),
            "tire_force_dyn": self.last.front_tire[:, 0] - self.tractor_params.front_tire_load,
        }

    def render_frame(self, i: int) -> np.ndarray:
        from envs.render.preview_suspension import render_frame

        return render_frame(self, i)


#: What `env.tractor` is (what a controller's engineer knows).
TRACTOR_DOC = "The tractor's public data (SuspensionTractor): parameters, valve map, preview distances, LiDAR period."


def make_task(num_envs: int, kwargs: dict[str, Any]) -> PreviewSuspensionTask:
    return PreviewSuspensionTask(num_envs, make_config(kwargs))


class PreviewSuspensionEnv(TaskEnv):
    """
    ## Description

    Semi-active damping of an agricultural tractor's hydro-pneumatic front axle with LiDAR
    road preview (Lee-thesis, docs/design.md#previewsuspension-v0). The tractor drives at constant speed over a
    random road; the agent sets the front damper's proportional valve each control step (or, with
    `action_mode="damping_force"`, the damper force the env asks the valve for).
    The thesis schedules the damping on a LiDAR road-roughness index and softens it ahead
    of detected bumps (the `roughness`, `bump_preview` and `preview_semi_active`
    baselines); `skyhook` is the classic semi-active reference.

    Physics (envs.core.plants.halfcar, eqs. 5–7, Table 9): body heave and pitch with the rear axle
    rigidly attached (a tractor has no rear suspension), front axle mass on unilateral
    tires; the front suspension is the two-cylinder gas spring (polytropic, accumulators
    precharged 15 and 50 bar, k ≈ 2.9e5 N/m at rest) with ±55 mm travel and rubber end
    stops; the valve (Table 2) maps current to damping c ∈ [5e3, 3e4] N s/m through its
    575 mA threshold, a 35 mA hysteresis and a 30 ms lag, so the damper only dissipates.
    Modes at rest: 1.41 Hz bounce, 2.09 Hz pitch, 7.0 Hz wheel hop. Roads
    (envs.core.roads.profiles): ISO 8608 profiles (w = 2) per surface, calibrated to Table
    10's passive accelerations, plus cos² speed bumps; the rear tire follows the front's
    track one wheelbase later. Every episode also simulates a passive twin (c = 1.5e4 N s/m)
    on the same road, for the improvement metrics of Tables 10 and 11.

    ## Action Space

    `Box(-1, 1, (1,), float32)`. In the default `action_mode="current"`: the valve current, −1 → 0 A,
    +1 → 1.5 A. Below the 575 mA threshold (action < −0.23) the valve is fully open (c_min); above it
    c rises linearly to c_max. Values outside [−1, 1] are clipped; NaN or inf raise `ValueError`.
    `envs.core.plants.halfcar.command_for_damping` gives the action for a wanted c.

    `action_mode="damping_force"` (like highway-env's action types: the abstraction a control engineer
    gives a learner): a ∈ [−1, 1] commands the damper's force on the body F* = a·`damping_force_max`
    (up positive, the axle gets −F*; the damper gives c·ṡ, ṡ the deflection rate, compression
    positive). The env converts it each control step as the semi-active baselines do: c* = F*/ṡ
    where the damper can give it (F*·ṡ > 0), else 0 (`envs.core.plants.halfcar.damping_for_force`),
    clipped to [c_min, c_max], so a force it cannot give becomes the nearest it can (c_min for the
    wrong sign or ṡ = 0, c_max for too much), then `command_for_damping` gives the valve command;
    the valve's lag and hysteresis stay the plant's. ṡ is the measured deflection rate exactly as
    the observation's `deflection_rate` shows it (float32 rounding and the ±2.5 m/s clip
    included), what a baseline reads. Commanding skyhook's force −c_sky·v_b / `damping_force_max`
    reproduces the `skyhook` baseline's episode (tests/test_suspension_action_mode.py).
    `previous_action` is then the previous force command a (0 at reset: at rest the damper gives no
    force). The baselines act on valve currents and refuse an env in this mode.

    ## Observation Space

    `Box(-high, high, (8 + K + 4F,), float32)`, clipped to the bounds below. K = `preview_points`
    (32) scan heights at the distances d = linspace(*`preview_window`, K) (0.5 … 5 m); F = 1 with
    `sensing_features=True`, else 0 (the last four blocks are left out); s_max = the suspension's
    `travel` (0.055 m); T_lidar = the LiDAR period 1/`lidar_frequency` (1/15 s). The blocks in vector
    order (an entry is the physical value divided by its scaling; `env.observation_layout.decode(obs)`
    gives the values back by name):

    | Observation | Name | Width | Unit | Scaling | Bound |
    |---|---|---|---|---|---|
    | body vertical acceleration above the front axle | `body_accel` | 1 | m/s² | / 2 | ±5 |
    | pitch rate | `pitch_rate` | 1 | rad/s | / 0.5 | ±5 |
    | front suspension deflection (compression +) | `deflection` | 1 | m | / s_max | ±2 |
    | deflection rate | `deflection_rate` | 1 | m/s | / 0.5 | ±5 |
    | front axle vertical acceleration | `axle_accel` | 1 | m/s² | / 20 | ±5 |
    | driving speed V (scaled by 40 km/h) | `speed` | 1 | m/s | / 11.1111 | ±1 |
    | previous (clipped) action | `previous_action` | 1 | – | 1 | ±1 |
    | age of the latest LiDAR scan | `scan_age` | 1 | s | / T_lidar | ±1 |
    | latest scan: road heights at d, relative to the road under the front axle | `scan` | K | m | / 0.1 | ±5 |
    | LiDAR roughness index (`RoughnessIndex`, 5 m forgetting; 0 until defined) | `roughness` | F | m | / 0.005 | ±5 |
    | bump flag: a bump crest detected (`BumpDetector`) and still ahead | `bump_ahead` | F | – | 1 | ±1 |
    | time until that crest reaches the front axle, capped at 2 s (2 s when none) | `time_to_bump` | F | s | / 2 | ±1 |
    | body vertical velocity: leaky (2 s) integral of the body accelerometer | `body_velocity` | F | m/s | / 0.2 | ±5 |

    Accelerations, deflection and its rate are the last physics substep's (computed at its
    start, 1 ms before the step ends); the pitch rate is the end state's. The scan is refreshed at
    `lidar_frequency` (15 Hz) and held in between; its heights are relative to the road under the
    front axle at the scan's instant, with `lidar_noise`. The roughness index (`RoughnessIndex`)
    and the bump detector (`BumpDetector`, both `envs.core.roads.sensing`) are computed by the
    baselines from the same scans; the optional sensing features give an agent the same processed
    signals (the blocks of width F, appended after the scan; the baselines do not read them).

    ## Rewards

    Mean over the step's substeps of the controlled tractor's
    −comfort_weight·a_body² (`info["reward_comfort"]`, a in m/s²)
    −holding_weight·(ΔF_tire/F_static)² (`info["reward_road_holding"]`, front tire dynamic
    force over its static load) −travel_weight·(s/0.055 m)² (`info["reward_travel"]`)
    −endstop_weight·[|s| > 0.055 m] (`info["reward_endstop"]`); weights 1, 1, 0.1, 1.

    With `reward_relative_to_passive=True` each term is instead the passive twin's cost minus
    the controlled tractor's (the same weighted term computed for both on the same road), over
    S = comfort_weight × the twin's mean a_body² over the episode's substeps so far (this
    step's included) + 1e-6: `info["reward_comfort"]` = comfort_weight·(a_twin² − a²)/S, and so on;
    the terms still sum to the reward. The `passive` baseline then earns exactly 0 at every step
    and a ride better than the twin's a positive return, on a scale per road rather than per
    surface (Table 10's passive RMS body accelerations differ 9.5× between pave and pebble, their
    squares 90×). The twin enters only the reward, never the observation; the episode metrics do
    not depend on the option. Default False: the absolute reward above.

    ## Starting State

    At rest in static equilibrium (the valve at the passive damping's current) with the rear
    axle 1 m onto the road; the profile fades in over the first 2 m ahead of the front axle,
    so the start carries no transient. Surface, speed, road and bumps are drawn per episode.

    ## Episode End

    Truncation after `duration` (20 s); no termination. At the last step
    `info["episode_metrics"]` holds (controlled tractor, SI units): `rms_body_accel` (above
    the front axle, m/s²), `rms_tire_force_dyn` (front, N), `rms_cg_accel` (heave at the
    body's CG), `rms_axle_disp` (RMS front suspension deflection, m), `max_deflection` (m),
    `endstop_hits` (contacts begun), `improvement_body_accel_pct` and
    `improvement_tire_force_pct` (100·(1 − controlled/passive) against the passive twin on
    the same road: Tables 10/11's improvement), `passive_rms_body_accel`,
    `passive_rms_tire_force_dyn` and `max_damper_power` (largest damper power input c·ṡ·(−ṡ)
    over the substeps, W: ≤ 0 by construction, c ≥ 0; reported as a guard that the damper
    never adds energy). There is no physical-limit oracle.

    ## Score

    `SCORE` (`envs.task.Score`, for leaderboards): per episode improvement_body_accel_pct / 100:
    0 is the passive twin on the same road (the metric's own reference, so no baseline is run),
    1 a body with no acceleration at all, a bound no semi-active damper reaches: scores are
    fractions of a perfect ride, small for every controller. Score `scenario="test"` (held out)
    for generalisation, `default` with seeds from 1000 for the in-distribution test set.

    ## Arguments

    | Keyword | Default | Meaning | Allowed |
    |---|---|---|---|
    | `scenario` | `"default"` | `"default"`, `"field"` (3–15 km/h, 2 bumps), `"bumps"` (pave, 3 bumps, 5 km/h: Table 8), `"transport"` (pave, 20–40 km/h, 1 bump), `"test"` (the held-out test set: a random surface at 10–16 km/h with 2 bumps) | the listed values |
    | `surface` | `"random"` | `"pave"`, `"bush"`, `"offroad"`, `"grass"`, `"pebble"` or `"random"` (uniform per episode) | the listed values |
    | `speed_kmh` | 8.0 | driving speed [km/h], a number or a (lo, hi) range | [1, 40], or a (lo, hi) pair within |
    | `bumps` | 0 | speed bumps per episode (at most one per 10 m of travel) | integer [0, 8] |
    | `bump_height`, `bump_length` | (0.04, 0.08), (0.4, 0.8) | cos² bump height and length [m], numbers or ranges | [0.005, 0.15], [0.2, 2], or pairs within |
    | `duration` | 20.0 | episode length [s] | [1, 120] |
    | `preview_window` | (0.5, 5.0) | (near, far) distances of the scan ahead of the front axle [m] | within [0, 8], far − near ≥ 0.5 |
    | `preview_points` | 32 | height samples per scan | integer [2, 128] |
    | `lidar_noise` | 0.003 | height noise std of each sample [m] | [0, 0.05] |
    | `lidar_frequency` | 15.0 | scan rate [Hz] (SICK TiM551) | [1, 50] |
    | `accel_noise_std` | 0.0 | accelerometer noise std [m/s²] | [0, 1] |
    | `sensing_features` | False | append the 4 sensing features (roughness index, bump flag, time to bump, body velocity) | `False`, `True` |
    | `spring_model` | `"gas"` | `"gas"` (polytropic cylinders) or `"linear"` (k_f = 3.0e5 N/m) | the listed values |
    | `tractor_params` | None | dict of `TractorParams` field overrides (masses, geometry, tire, gas spring, end stops, passive damping) | `None`, or fields and ranges below |
    | `valve_time_constant`, `valve_hysteresis`, `valve_threshold` | 0.03 s, 0.035 A, 0.575 A | valve lag, hysteresis, threshold current | [0.001, 0.5], [0, 0.5], [0, 1.4] |
    | `damping_min`, `damping_max` | 5e3, 3e4 | valve damping range [N s/m] | [0, 1e5], [1e3, 2e5], min < max |
    | `comfort_weight`, `holding_weight`, `travel_weight`, `endstop_weight` | 1, 1, 0.1, 1 | reward weights | [0, 100] |
    | `reward_relative_to_passive` | False | each reward term as the passive twin's cost minus the tractor's, over the twin's running mean comfort cost (see Rewards) | `False`, `True` |
    | `action_mode` | `"current"` | what an action commands: `"current"` (the valve current) or `"damping_force"` (the damper's force on the body F* = a·`damping_force_max`, turned into a valve command at the measured deflection rate; see Action Space) | the listed values |
    | `damping_force_max` | 1.5e4 | F* at a = ±1 in `damping_force` mode [N] (c_max × 0.5 m/s: covers the largest force skyhook asks for on every scenario, 13.7 kN) | (0, 5e5] |
    | `policy_frequency`, `simulation_frequency` | 50, 1000 | control and physics rates [Hz]: a whole multiple, at most 1000 substeps per control step | integer [10, 1000], integer [100, 20000] |

    `tractor_params` fields (`envs.core.plants.halfcar.TRACTOR_BOUNDS`, SI units; compact to large
    tractors with a suspended front axle):

    | Field | Default | Allowed | Field | Default | Allowed |
    |---|---|---|---|---|---|
    | `body_mass` [kg] | 3600 | [500, 2e4] | `piston_diameter`, `rod_diameter` [m] | 0.050, 0.032 | [0.025, 0.16], [0.012, 0.12] and rod < piston |
    | `front_axle_mass` [kg] | 400 | [50, 2000] | `precharge_piston`, `precharge_rod` [Pa] | 50, 15 bar | [2, 200] bar |
    | `rear_axle_mass` [kg] | 900 | [100, 5000] | `accumulator_piston`, `accumulator_rod` [m³] | 0.8e-3, 1.0e-3 | [1e-4, 1e-2] |
    | `pitch_inertia` [kg m²] | 8000 | [100, 1e5] | `rod_pressure` [Pa] | 30 bar | [2, 250] bar |
    | `cg_to_front`, `cg_to_rear` [m] | 1.2, 1.5 | [0.3, 2.5] | `polytropic` | 1.4 | [1.0, 1.7] |
    | `tire_stiffness` [N/m] | 4.6e5 | [1e5, 3e6] | `travel` [m] | 0.055 | [0.02, 0.15] |
    | `tire_damping` [N s/m] | 5000 | [0, 2e4] | `endstop_stiffness` [N/m] | 2e6 | [1e5, 2e7] |
    | `linear_stiffness` [N/m] | 3e5 | [2e4, 3e6] | `endstop_damping` [N s/m] | 2e4 | [0, 2e5] |
    | `cylinders` | 2 | integer [1, 4] | `passive_damping` [N s/m] | 1.5e4 | [0, 2e5], within [damping_min, damping_max] |

    Invalid or unknown keywords raise `ValueError` naming the key, the value and the allowed
    range; so do tractors the model cannot represent: a static tyre deflection (axle load
    over `tire_stiffness`) above 0.12 m, and with the gas spring a `rod_diameter` not below
    `piston_diameter`, a static pressure below its accumulator's precharge (`rod_pressure` <
    `precharge_rod`, or the piston side's (front load + rod force)/piston area below
    `precharge_piston`), a piston-side pressure above 350 bar, or less than 40 % of either
    side's gas left at full travel. Settings the explicit physics cannot integrate stably
    are refused too (a light front axle, stiff buffers or a large `damping_max` at a low
    `simulation_frequency`: the linearised tractor at its stiffest, the suspension at the
    gas spring's largest stiffness within the travel plus the buffer, needs ω·dt ≤ 0.5, and
    at its most damped c·dt/m ≤ 1), as is a `passive_damping` outside [damping_min,
    damping_max], and a batch whose roads (`duration`, `speed_kmh`, `preview_window`,
    `tractor_params`) or step buffers would not fit in memory.

    ## Vectorized environment

    `gym.make_vec("chassis/PreviewSuspension-v0", num_envs=N, vectorization_mode="vector_entry_point")`
    returns `PreviewSuspensionVectorEnv`: the same batched core with N rows, same-step
    autoreset. Sub-env i reset with seed s behaves exactly like this env reset with seed s + i.

    ## Version History

    * v0: initial version.
    """

    make_task = staticmethod(make_task)
    tractor = public_data("tractor", TRACTOR_DOC)


class PreviewSuspensionVectorEnv(TaskVectorEnv):
    """Native batched PreviewSuspension-v0 (see `PreviewSuspensionEnv`). Same-step autoreset."""

    make_task = staticmethod(make_task)
    tractor = public_data("tractor", TRACTOR_DOC)
