"""chassis/Cornering-v0: accelerating or braking through a low-friction corner with four
in-wheel motors (Fuse-thesis chapters 5–6, the FPEV2-Kanon's cornering experiments)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from envs.batched import TaskEnv, TaskVectorEnv
from envs.car import ACTION_DEFAULTS as CAR_ACTION_DEFAULTS
from envs.car import ACTION_VALIDATORS as CAR_ACTION_VALIDATORS
from envs.config import (
    CAR_DOC,
    VEHICLE_DEFAULTS,
    VEHICLE_VALIDATORS,
    Domain,
    Validator,
    build_vehicle,
    check_rates,
    choice,
    number,
    number_or_range,
    optional,
    resolve_config,
    with_domain,
)
from envs.core import rng
from envs.core.batch import BatchState, batch_field
from envs.core.constants import GRAVITY
from envs.core.control.cornering import PathFollower, WheelSlipControl
from envs.core.limits.cornering import arc_limit, path_acceleration
from envs.core.roads.track import build_track, curvature_at, lane_coordinates, mu_at
from envs.core.tires.combined_slip import TIRE_MODELS, TireParams, workload
from envs.core.tires.curves import slip_ratio
from envs.core.vehicles.planar import (
    PlanarGeometry,
    PlanarRecord,
    PlanarState,
    planar_step,
    steady_cornering,
    wheel_kinematics,
)
from envs.core.vehicles.presets import VehicleParams
from envs.core.vehicles.steering import SERVOS, SteeringColumn, SteeringParams
from envs.task import Block, ObservationLayout, Score, StagedTask, public_data

#: Observation scales: speeds [m/s], lateral velocity [m/s], yaw rate [rad/s], heading error
#: [rad], curvature [1/m] (stored × 10 m), slip angle [rad].
SPEED_SCALE = 10.0
LATERAL_SPEED_SCALE = 2.0
YAW_RATE_SCALE = 1.0
HEADING_SCALE = 0.5
CURVATURE_SCALE = 0.1
SLIP_ANGLE_SCALE = 0.2
#: Uniform draws per reset and environment: radius, μmax, entry speed, direction, turn side.
RESET_DRAWS = 5
#: Time step [s] of the friction-circle limit's integration (RK4; within 3e-5 of 1e-5 s).
ORACLE_DT = 1e-2
#: Limits kept per task, keyed by the corner (fixed scenarios solve theirs once).
ORACLE_CACHE_SIZE = 4096
#: The entry's lateral demand V²/R may use at most this share of μmax g (steady start).
MAX_ENTRY_UTILIZATION = 0.95
#: Control steps of CG positions kept for drawing the travelled path.
TRAIL_LENGTH = 1000
#: The arc's index among the track's segments (approach straight, arc, exit straight).
ARC = 1
#: The friction circle must leave at least this along-path acceleration [m/s²] at the entry,
#: after the driving resistance: below it the limit's mean acceleration (limit_ratio's
#: denominator) approaches zero.
MIN_ENTRY_ACCEL = 0.2
#: The kinematic steering of the tightest arc, wheelbase/R, may use at most this share of the
#: steering range (the steady start must be reachable).
MAX_ENTRY_STEER = 0.8
#: What an action commands (keyword `action_mode`, like highway-env's action types): "torque" (the default) the
#: four wheel torques and the steering angle; "slip_target" each wheel's slip ratio λ*_i = a_i·`slip_target_max`,
#: tracked by the env's inner SRC loop (the baselines' `WheelSlipControl`), and the steering angle;
#: "slip_target_path_following" the four slip ratios only, the env's path follower (the baselines' steering
#: law, `PathFollower`) steering: the λ-Method's own question, which slip per wheel, left to the learner.
ACTION_MODES = ("torque", "slip_target", "slip_target_path_following")
#: The keywords that set what an action means: an agent is scored on an env built with the values it was trained
#: with (`envs.observation_keywords`).
ACTION_KEYWORDS = ("action_mode", "slip_target_max", "slip_control_natural_frequency")
METRICS = (
    "mean_long_accel",
    "exit_speed",
    "section_time",
    "section_distance",
    "max_lateral_error",
    "rms_steer_error",
    "mean_workload",
    "min_workload",
    "off_road",
    "completed",
    "oracle_mean_long_accel",
    "oracle_exit_speed",
    "oracle_section_time",
    "on_path",
    "limit_ratio",
)


def _distances(key: str, value: Any) -> tuple[float, ...]:
    ok = isinstance(value, (list, tuple)) and 1 <= len(value) <= 16
    if ok:
        try:
            values = tuple(number(0.0, 100.0)(key, v) for v in value)
        except ValueError:
            ok = False
    if not ok or list(values) != sorted(values):
        raise ValueError(f"{key}={value!r} is invalid: expected 1 to 16 increasing distances in [0, 100] m")
    return values


with_domain(_distances, Domain("examples", examples=((0.0,), (0.0, 2.0, 4.0, 8.0, 12.0), tuple(range(0, 100, 7)))))
_mu_or_none = optional(number(0.05, 2.0))


#: The observation (never μmax), K = len(`preview_distances`) curvature preview points; the steering
#: angle is scaled by δ_max = `steer_angle_max`, the lateral offset by half the lane width w/2 =
#: `lane_width`/2. The keywords that set K, δ_max and w/2 shape the observation: an agent is scored on
#: an env built with the values it was trained with.
OBSERVATION = ObservationLayout(
    (
        Block("forward_velocity", "body velocity v_x (forward)", "m/s", SPEED_SCALE, 5.0),
        Block("lateral_velocity", "body velocity v_y (left)", "m/s", LATERAL_SPEED_SCALE, 5.0),
        Block("yaw_rate", "yaw rate r", "rad/s", YAW_RATE_SCALE, 5.0),
        Block("wheel_speed", "wheel rim speeds r_w ω (FL, FR, RL, RR)", "m/s", SPEED_SCALE, 5.0, 4),
        Block("steer", "steering angle δ", "rad", "δ_max", 1.0),
        Block("long_accel", "measured acceleration a_x (body frame)", "m/s²", GRAVITY, 5.0),
        Block("lat_accel", "measured acceleration a_y (body frame)", "m/s²", GRAVITY, 5.0),
        Block("lateral_offset", "lateral offset from the lane centre (left +)", "m", "(w/2)", 5.0),
        Block("heading_error", "heading error ψ − ψ_lane", "rad", HEADING_SCALE, 5.0),
        Block(
            "curvature_preview",
            "lane curvature at `preview_distances` ahead (left +)",
            "1/m",
            CURVATURE_SCALE,
            5.0,
            "K",
        ),
        Block("slip", "slip ratios from the measured speeds (eq. 2-15)", "–", 1.0, 1.0, 4),
        Block("slip_angle", "slip angles from the measured velocities, yaw rate, δ", "rad", SLIP_ANGLE_SCALE, 5.0, 4),
        Block("direction", "scenario direction: +1 traction, −1 braking", "–", 1.0, 1.0),
        Block("previous_action", "previous wheel commands (clipped) and steering command / δ_max", "–", 1.0, 1.0, 5),
    ),
    sizes={"K": ("preview_distances",), "δ_max": ("steer_angle_max",), "(w/2)": ("lane_width",)},
)


def default_config() -> dict[str, Any]:
    """Every keyword of Cornering-v0 with its default (the `default` scenario)."""
    return {
        "scenario": "default",
        "direction": "random",
        "tire_model": "magic_formula",
        **VEHICLE_DEFAULTS,
        "radius": (12.0, 20.0),
        "arc_angle_deg": 30.0,
        "turn": "random",
        "mu_max": (0.35, 0.5),
        "mu_exit": None,
        "entry_speed": (4.0, 6.0),
        "lambda_p0": 0.16,
        "phi": 0.8,
        "steer_angle_max": SteeringParams().angle_max,
        "steer_rate_max": SteeringParams().rate_max,
        "steering_column": None,
        "lane_width": 4.0,
        "path_tolerance": 0.2,
        "approach_length": 10.0,
        "exit_length": 20.0,
        "preview_distances": (0.0, 2.0, 4.0, 8.0, 12.0),
        "stop_speed": 0.5,
        "duration": 10.0,
        "policy_frequency": 500,
        "simulation_frequency": 1000,
        "speed_noise_std": 0.0,
        "yaw_rate_noise_std": 0.0,
        "accel_noise_std": 0.0,
        "progress_weight": 1.0,
        "accel_weight": 1.0,
        "lateral_weight": 1.0,
        "off_road_penalty": 2.0,
        "off_path_penalty": 0.0,
        # The longitudinal envs' action-mode defaults: the same slip range and inner-loop pole.
        **CAR_ACTION_DEFAULTS,
    }


#: The thesis' experiment: the FPEV2-Kanon enters a slippery corner at V_ref = 6 m/s. With
#: R = 15 m and μmax = 0.35 the entry's lateral acceleration V²/R = 2.4 m/s² is 70 % of the
#: friction limit μmax g, leaving ±2.45 m/s² along the path at the entry.
CORNER = {"radius": 15.0, "mu_max": 0.35, "entry_speed": 6.0, "turn": "left"}
SCENARIOS: dict[str, dict[str, Any]] = {
    "default": {},
    "traction": {**CORNER, "direction": "traction"},
    "braking": {**CORNER, "direction": "braking"},
    # Held-out test distribution (train on `default`): wider arcs (R 20–30 m against 12–20: less
    # steering and curvature, a longer arc), lower friction (μmax 0.25–0.35 against 0.35–0.5)
    # and faster entries (5–6.5 m/s against 4–6), so that the entry's lateral demand V²/R,
    # 0.24–0.86 of μmax g, spans what the default's does (0.16–0.87) from other corners. Car,
    # tires, steering and preview as in `default` (they set the spaces).
    "test": {"radius": (20.0, 30.0), "mu_max": (0.25, 0.35), "entry_speed": (5.0, 6.5)},
}

#: The leaderboard's per-episode score (envs.task.Score): limit_ratio itself, 0 = a section not completed on the
#: path, 1 = the friction-circle limit on the centre line. Not relative to `conventional`: that baseline already
#: comes within 0.01 of the limit on most default corners, so a score relative to it would divide by the floor.
SCORE = Score(
    "limit_ratio",
    None,
    1.0,
    floor=0.02,
    reference_value=0.0,
    why="limit_ratio is already the share of the point-mass friction-circle limit a section reaches (0 off the path "
    "or unfinished); the fixed-slip `conventional` baseline sits within 0.01 of that limit on most default corners, "
    "so a score with it as 0 would be that gap over the floor, its differences magnified 50-fold.",
)

VALIDATORS: dict[str, Validator] = {
    "scenario": choice(tuple(SCENARIOS)),
    "direction": choice(("traction", "braking", "random")),
    "tire_model": choice(TIRE_MODELS),
    **VEHICLE_VALIDATORS,
    "radius": number_or_range(3.0, 500.0),
    "arc_angle_deg": number(5.0, 180.0),
    "turn": choice(("left", "right", "random")),
    "mu_max": number_or_range(0.05, 2.0),
    "mu_exit": _mu_or_none,
    "entry_speed": number_or_range(1.0, 40.0),
    "lambda_p0": number(0.02, 0.5),
    "phi": number(0.2, 2.0),
    "steer_angle_max": number(0.01, 1.0),
    "steer_rate_max": number(0.01, 100.0),
    "steering_column": optional(choice(SERVOS)),
    "lane_width": number(0.5, 50.0),
    "path_tolerance": number(0.01, 25.0),
    "approach_length": number(1.0, 200.0),
    "exit_length": number(1.0, 200.0),
    "preview_distances": _distances,
    "stop_speed": number(0.1, 5.0),
    "duration": number(0.1, 120.0),
    "policy_frequency": number(10, 10000, integer=True),
    "simulation_frequency": number(100, 50000, integer=True),
    "speed_noise_std": number(0.0, 10.0),
    "yaw_rate_noise_std": number(0.0, 10.0),
    "accel_noise_std": number(0.0, 100.0),
    "progress_weight": number(0.0, 1e3),
    "accel_weight": number(0.0, 1e3),
    "lateral_weight": number(0.0, 1e3),
    "off_road_penalty": number(0.0, 1e6),
    "off_path_penalty": number(0.0, 1e6),
    "action_mode": choice(ACTION_MODES),
    "slip_target_max": CAR_ACTION_VALIDATORS["slip_target_max"],
    "slip_control_natural_frequency": CAR_ACTION_VALIDATORS["slip_control_natural_frequency"],
}


def specific_resistance(vehicle: VehicleParams) -> tuple[float, float, float]:
    """The car's driving resistance per unit mass, (a, b, c)/M: the arc limit's deceleration."""
    return vehicle.drag_a / vehicle.mass, vehicle.drag_b / vehicle.mass, vehicle.drag_c / vehicle.mass


def make_config(kwargs: dict[str, Any]) -> dict[str, Any]:
    """Validated configuration of Cornering-v0 (defaults ← scenario ← kwargs)."""
    config = resolve_config("Cornering-v0", default_config(), VALIDATORS, SCENARIOS, kwargs)
    check_rates("Cornering-v0", config)
    if config["simulation_frequency"] < 500:
        raise ValueError(
            f"Cornering-v0: simulation_frequency={config['simulation_frequency']} is invalid: "
            "the wheel slip dynamics need a physics step of at most 2 ms (>= 500 Hz)"
        )
    worst = config["entry_speed"][1] ** 2 / (config["radius"][0] * config["mu_max"][0] * GRAVITY)
    if worst > MAX_ENTRY_UTILIZATION:
        raise ValueError(
            f"Cornering-v0: entry_speed={config['entry_speed']}, radius={config['radius']}, "
            f"mu_max={config['mu_max']} are invalid: the fastest entry on the tightest, most slippery arc "
            f"needs V²/R = {worst:.2f} μmax g, expected at most {MAX_ENTRY_UTILIZATION}"
        )
    vehicle = build_vehicle(config)
    speed, radius, mu = config["entry_speed"][1], config["radius"][0], config["mu_max"][0]
    left = float(path_acceleration(np.array([speed]), radius, mu, 1.0, specific_resistance(vehicle))[0])
    if left < MIN_ENTRY_ACCEL:
        raise ValueError(
            f"Cornering-v0: entry_speed={config['entry_speed']}, radius={config['radius']}, "
            f"mu_max={config['mu_max']} with the driving resistance of vehicle/vehicle_params are invalid: "
            "the fastest entry on the tightest, most slippery arc "
            f"leaves {left:.3f} m/s² along the path after the driving resistance, expected at least {MIN_ENTRY_ACCEL}"
        )
    if vehicle.wheelbase / radius > MAX_ENTRY_STEER * config["steer_angle_max"]:
        raise ValueError(
            f"Cornering-v0: radius={config['radius']} is invalid for the wheelbase of vehicle/vehicle_params: "
            f"the {vehicle.name} needs about wheelbase/R = {vehicle.wheelbase / radius:.2f} rad of steering on it, "
            f"more than {MAX_ENTRY_STEER} of steer_angle_max={config['steer_angle_max']}"
        )
    if config["stop_speed"] >= config["entry_speed"][0]:
        raise ValueError(
            f"Cornering-v0: stop_speed={config['stop_speed']} is invalid: "
            f"it must be below the entry speed {config['entry_speed']}"
        )
    return config


@dataclass
class Episode(BatchState):
    """Per-episode state besides the car's and the corner's: the last command, the inner slip loop's
    integrator (slip-target modes), the last step's tire workloads (FL, FR, RL, RR), the metrics' running sums
    and peaks, and the section's end (time, speed and arc length from the arc's start; the end speed starts at
    the entry speed)."""

    previous_action: np.ndarray = batch_field((5,))
    slip_integral: np.ndarray = batch_field((4,))
    workload: np.ndarray = batch_field((4,))
    workload_sum: np.ndarray = batch_field((4,))
    max_lateral: np.ndarray = batch_field()
    steer_error_sum: np.ndarray = batch_field()
    off_road: np.ndarray = batch_field(fill=False, dtype=bool)
    completed: np.ndarray = batch_field(fill=False, dtype=bool)
    end_time: np.ndarray = batch_field()
    end_speed: np.ndarray = batch_field()
    end_s: np.ndarray = batch_field()


@dataclass(frozen=True)
class StepRecord:
    """What one control period leaves for the later stages: the physics' substep means and the
    lane coordinates before the step (the section's end is interpolated inside the step)."""

    planar: PlanarRecord
    s_before: np.ndarray
    speed_before: np.ndarray
    off_road: np.ndarray


class CorneringTask(StagedTask):
    """Batched task logic of Cornering-v0; the single env is a batch of one."""

    def __init__(self, num_envs: int, config: dict[str, Any]):
        self.num_envs = num_envs
        self.config = config
        self.car = build_vehicle(config)
        self.geometry = PlanarGeometry.of(self.car)
        eps = SteeringParams(config["steer_angle_max"], config["steer_rate_max"])
        self.steering = (
            eps if config["steering_column"] is None else SteeringColumn(num_envs, config["steering_column"], eps)
        )
        self.model = config["tire_model"]
        self.dt = 1.0 / config["policy_frequency"]
        self.n_substeps = config["simulation_frequency"] // config["policy_frequency"]
        self.max_steps = int(round(config["duration"] * config["policy_frequency"]))
        self.half_width = 0.5 * config["lane_width"]
        self.preview = np.asarray(config["preview_distances"])
        self.noise = (config["speed_noise_std"], config["yaw_rate_noise_std"], config["accel_noise_std"])
        self.dt_column = np.full(num_envs, self.dt)

        zeros = lambda: np.zeros(num_envs)  # noqa: E731
        self.state = PlanarState.rolling(num_envs, 1.0)
        self.track = build_track(np.ones((num_envs, 3)), np.zeros((num_envs, 3)), np.ones((num_envs, 3)))
        self.tire = TireParams(
            np.ones((num_envs, 4)), np.full((num_envs, 4), config["lambda_p0"]), np.full((num_envs, 4), config["phi"])
        )
        self.streams = rng.seed_states(np.arange(num_envs))
        self.steps = np.zeros(num_envs, dtype=np.int64)
        self.entry_speed, self.sign = zeros(), np.ones(num_envs)  # the corner: V_e, +1 traction / −1 braking
        self.s, self.lateral, self.heading_error, self.speed = zeros(), zeros(), zeros(), zeros()
        self.episode = Episode.zeros(num_envs)
        self.oracle = {key: zeros() for key in ("exit_speed", "section_time", "mean_long_accel")}
        self.oracle_cache: dict[tuple[float, float, float, bool], dict[str, float]] = {}
        self.last_record: PlanarRecord | None = None
        self.trail = np.zeros((num_envs, TRAIL_LENGTH, 2))  # recent CG positions, for rendering
        self.observation_layout = OBSERVATION.resolve(
            K=len(self.preview), **{"δ_max": self.steering.angle_max, "(w/2)": self.half_width}
        )
        self.obs = self.observation_layout.zeros(num_envs)
        self.action_mode = config["action_mode"]
        self.agent_steers = self.action_mode != "slip_target_path_following"
        if self.action_mode != "torque":
            # The baselines' loops with their defaults (ζ = 1, the path follower's tuned gains).
            self.slip_target_max = config["slip_target_max"]
            natural_frequency = config["slip_control_natural_frequency"]
            self.slip_control = WheelSlipControl.of(self.car, config["lambda_p0"], natural_frequency, 1.0, self.dt)
        if not self.agent_steers:
            self.path_follower = PathFollower.of(self.car, self.preview)
        self.single_action_space = spaces.Box(-1.0, 1.0, (5 if self.agent_steers else 4,), np.float32)
        self.single_observation_space = self.observation_layout.space()
        self.primary_metric = SCORE.primary
        self._check_steady_start()

    def _check_steady_start(self) -> None:
        """Solve the steady start at every corner of the entry speed × radius × μmax ranges, so
        a car and corner that have no steady turn are refused here, not at some reset."""
        cfg = self.config
        corners = np.array(np.meshgrid(cfg["entry_speed"], cfg["radius"], cfg["mu_max"])).reshape(3, -1)
        speed, radius, mu = corners
        n = speed.size
        tire = TireParams(
            np.repeat(mu[:, None], 4, axis=1), np.full((n, 4), cfg["lambda_p0"]), np.full((n, 4), cfg["phi"])
        )
        try:
            steady_cornering(self.model, self.car, self.geometry, tire, speed, 1.0 / radius)
        except ValueError:
            raise ValueError(
                f"Cornering-v0: vehicle/vehicle_params, tire_model={self.model!r}, lambda_p0={cfg['lambda_p0']}, "
                f"phi={cfg['phi']}, entry_speed={cfg['entry_speed']}, radius={cfg['radius']}, mu_max={cfg['mu_max']} "
                "are invalid: the car has no steady turn at some "
                "entry (its inner wheels lift or its tires saturate: "
                "e.g. a high CG over a short wheelbase or narrow track)"
            ) from None

    # ---------------------------------------------------------------- reset
    @property
    def arc_start(self) -> np.ndarray:
        return self.track.start_s[:, ARC]

    @property
    def arc_end(self) -> np.ndarray:
        return self.track.start_s[:, ARC] + self.track.length[:, ARC]

    def reset(self, index: np.ndarray) -> None:
        """Draw new corners for rows `index` from their own streams; start them in steady
        cornering at the arc's entry; solve their friction-circle limits."""
        cfg = self.config
        self.streams[index], u = rng.uniform(self.streams[index], RESET_DRAWS)
        radius = rng.draw(cfg["radius"], u[:, 0])
        mu = rng.draw(cfg["mu_max"], u[:, 1])
        speed = rng.draw(cfg["entry_speed"], u[:, 2])
        braking = (
            (u[:, 3] < 0.5) if cfg["direction"] == "random" else np.full(len(index), cfg["direction"] == "braking")
        )
        left = (u[:, 4] < 0.5) if cfg["turn"] == "random" else np.full(len(index), cfg["turn"] == "left")
        curvature = np.where(left, 1.0, -1.0) / radius
        self.entry_speed[index], self.sign[index] = speed, np.where(braking, -1.0, 1.0)
        self._build_tracks(index, curvature, mu)
        self.tire.mu_max[index] = mu[:, None]
        tire = self.tire.take(index)
        self.state.assign(index, steady_cornering(self.model, self.car, self.geometry, tire, speed, curvature))
        self.steps[index] = 0
        self.episode.clear(index)
        self.episode.end_speed[index] = speed
        if self.last_record is not None:  # no forces yet in the new episodes' frames and traces
            self.last_record.clear(index)
        if isinstance(self.steering, SteeringColumn):
            self.steering.clear(index)
        self._solve_oracle(index, speed, radius, mu, braking)
        self._locate(index)
        self.trail[index] = np.stack([self.state.x[index], self.state.y[index]], axis=1)[:, None, :]
        self.observe(index, None)

    def _solve_oracle(
        self, index: np.ndarray, speed: np.ndarray, radius: np.ndarray, mu: np.ndarray, braking: np.ndarray
    ) -> None:
        """The friction-circle limit of the new corners, from the cache where solved before."""
        keys = [(float(a), float(b), float(c), bool(d)) for a, b, c, d in zip(speed, radius, mu, braking)]
        missing = sorted({key for key in keys if key not in self.oracle_cache})
        if missing:
            v, r, m, b = (np.array(column) for column in zip(*missing))
            length = r * np.deg2rad(self.config["arc_angle_deg"])
            resistance = specific_resistance(self.car)
            limit = arc_limit(v, r, m, length, b, resistance, self.config["stop_speed"], ORACLE_DT)
            if len(self.oracle_cache) + len(missing) > ORACLE_CACHE_SIZE:
                self.oracle_cache.clear()
            for k, key in enumerate(missing):
                self.oracle_cache[key] = {name: float(value[k]) for name, value in limit.items()}
        for name in self.oracle:
            self.oracle[name][index] = [self.oracle_cache[key][name] for key in keys]

    def _build_tracks(self, index: np.ndarray, curvature: np.ndarray, mu: np.ndarray) -> None:
        """Approach, arc and exit for rows `index`; the arc starts at the origin along +x."""
        cfg = self.config
        n = len(index)
        arc_length = np.deg2rad(cfg["arc_angle_deg"]) / np.abs(curvature)
        lengths = np.stack([np.full(n, cfg["approach_length"]), arc_length, np.full(n, cfg["exit_length"])], axis=1)
        kappa = np.stack([np.zeros(n), curvature, np.zeros(n)], axis=1)
        exit_mu = mu if cfg["mu_exit"] is None else np.full(n, cfg["mu_exit"])
        friction = np.stack([mu, mu, exit_mu], axis=1)
        self.track.assign(index, build_track(lengths, kappa, friction, x0=-cfg["approach_length"]))

    def _locate(self, index: Any) -> None:
        """Lane coordinates and speed of rows `index` from the state."""
        st = self.state
        track = self.track.take(index)
        self.s[index], self.lateral[index], self.heading_error[index], _ = lane_coordinates(
            track, st.x[index], st.y[index], st.heading[index]
        )
        self.speed[index] = np.hypot(st.vx[index], st.vy[index])

    # ---------------------------------------------------------------- step stages
    def advance(self, action: np.ndarray) -> StepRecord:
        """Wheel torques and steering → physics substeps; the new lane coordinates."""
        # Each wheel's μmax from the segment under it (wheel arc length ≈ s + x_i), per step.
        self.tire.mu_max[:] = mu_at(self.track, self.s[:, None] + self.geometry.wheel_x)
        s_before, speed_before = self.s.copy(), self.speed.copy()
        wheel_command, steer_command = self.command(action)
        torque = wheel_command * self.geometry.torque_max
        steer = steer_command * self.steering.angle_max
        sub_dt = self.dt / self.n_substeps
        record = planar_step(
            self.model,
            self.car,
            self.geometry,
            self.steering,
            self.state,
            self.tire,
            torque,
            steer,
            sub_dt,
            self.n_substeps,
        )
        self.last_record = record
        self.episode.previous_action[:, :4] = action[:, :4]
        self.episode.previous_action[:, 4] = steer_command
        self._locate(slice(None))
        return StepRecord(record, s_before, speed_before, np.abs(self.lateral) > self.half_width)

    def command(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(wheel torques / each motor's limit (N, 4), steering / δ_max (N,)) for the clipped action. Torque
        mode: the action itself. Slip-target modes: one step of the inner SRC towards λ* = a·slip_target_max
        and the agent's or the path follower's steering, both on the current observation decoded (noise and
        float32 rounding included: what a baseline reads)."""
        if self.action_mode == "torque":
            return action[:, :4], action[:, 4]
        signals = self.observation_layout.decode(self.obs)
        episode = self.episode
        slip_target = action[:, :4] * self.slip_target_max
        torque, episode.slip_integral = self.slip_control.torque(signals, slip_target, episode.slip_integral)
        if self.agent_steers:
            return torque, action[:, 4]
        return torque, np.clip(self.path_follower.steer(signals) / self.steering.angle_max, -1.0, 1.0)

    def reward_terms(self, action: np.ndarray, record: StepRecord) -> dict[str, np.ndarray]:
        """Per-step reward components, each scaled to about 1 per episode (see the docstring)."""
        cfg = self.config
        arc_length = self.track.length[:, ARC]
        cruise = self.entry_speed * self.dt
        ds = self.s - record.s_before
        # Traction: distance beyond cruising at the entry speed; braking: distance travelled.
        progress = np.where(self.sign > 0, ds - cruise, -ds) / arc_length
        accel = self.sign * (self.speed - record.speed_before) / self.entry_speed
        time_share = cruise / arc_length
        lateral = -time_share * (np.minimum(np.abs(self.lateral), self.half_width) / cfg["path_tolerance"]) ** 2
        # The step the lateral error first exceeds the tolerance: from then on the section scores 0.
        tolerance = cfg["path_tolerance"]
        leaves_path = (np.abs(self.lateral) > tolerance) & (self.episode.max_lateral <= tolerance)
        return {
            "reward_progress": cfg["progress_weight"] * progress,
            "reward_accel": cfg["accel_weight"] * accel,
            "reward_lateral": cfg["lateral_weight"] * lateral,
            "reward_off_road": -cfg["off_road_penalty"] * record.off_road,
            "reward_off_path": -cfg["off_path_penalty"] * leaves_path,
        }

    def terminated(self, record: StepRecord) -> np.ndarray:
        """Off the lane, past the arc's end, or (braking) stopped; the section's end of the rows
        that end now, truncated ones included."""
        episode, off_road = self.episode, record.off_road
        passed = self.s >= self.arc_end
        stopped = (self.sign < 0) & (self.speed <= self.config["stop_speed"])
        finished = (passed | stopped) & ~off_road
        self._end_section(finished | off_road, passed, record)
        episode.off_road |= off_road
        episode.completed |= finished
        terminated = finished | off_road
        truncated = (self.steps >= self.max_steps) & ~terminated
        self._end_section(truncated, np.zeros_like(truncated), record)
        return terminated

    def _end_section(self, rows: np.ndarray, at_arc_end: np.ndarray, record: StepRecord) -> None:
        """Record the end time, speed and arc length of rows ending now, interpolated inside
        the last step to where s reached the arc's end or the speed the stop speed."""
        if not rows.any():
            return
        s_before, speed_before = record.s_before, record.speed_before
        ds = self.s - s_before
        dv = speed_before - self.speed
        to_end = np.where(ds > 1e-12, (self.arc_end - s_before) / np.where(ds > 1e-12, ds, 1.0), 1.0)
        to_stop = np.where(dv > 1e-12, (speed_before - self.config["stop_speed"]) / np.where(dv > 1e-12, dv, 1.0), 1.0)
        stopping = (self.sign < 0) & (self.speed <= self.config["stop_speed"])
        # Whichever happened first inside the step: the arc's end or the stop.
        fraction = np.where(
            at_arc_end & stopping,
            np.minimum(to_end, to_stop),
            np.where(at_arc_end, to_end, np.where(stopping, to_stop, 1.0)),
        )
        fraction = np.clip(fraction, 0.0, 1.0)
        time = (self.steps - 1 + fraction) * self.dt
        speed = speed_before - fraction * dv
        s = s_before + fraction * ds
        episode = self.episode
        episode.end_time = np.where(rows, time, episode.end_time)
        episode.end_speed = np.where(rows, speed, episode.end_speed)
        episode.end_s = np.where(rows, s - self.arc_start, episode.end_s)

    def observe(self, index: Any, record: StepRecord | None) -> None:
        """Sensors → scaled observation rows (noise-free at reset, record None)."""
        st = self.state
        vx, vy, yaw_rate = st.vx[index], st.vy[index], st.yaw_rate[index]
        wheel, ax, ay = st.wheel_speed[index], st.ax[index], st.ay[index]
        if record is not None and any(self.noise):
            self.streams, z = rng.normal(self.streams, 9)
            vx, vy = vx + self.noise[0] * z[:, 0], vy + self.noise[0] * z[:, 1]
            wheel = wheel + self.noise[0] * z[:, 2:6]
            yaw_rate = yaw_rate + self.noise[1] * z[:, 6]
            ax, ay = ax + self.noise[2] * z[:, 7], ay + self.noise[2] * z[:, 8]
        _, contact_speed, slip_angle, _ = wheel_kinematics(vx, vy, yaw_rate, st.steer[index], self.geometry)
        ahead = self.s[index][:, None] + self.preview
        self.observation_layout.write(
            self.obs,
            index,
            forward_velocity=vx,
            lateral_velocity=vy,
            yaw_rate=yaw_rate,
            wheel_speed=wheel,
            steer=st.steer[index],
            long_accel=ax,
            lat_accel=ay,
            lateral_offset=self.lateral[index],
            heading_error=self.heading_error[index],
            curvature_preview=curvature_at(self.track.take(index), ahead),
            slip=slip_ratio(wheel, contact_speed),
            slip_angle=slip_angle,
            direction=self.sign[index],
            previous_action=self.episode.previous_action[index],
        )

    def accumulate(self, record: StepRecord) -> None:
        """The travelled path; each tire's workload, its sum, the peak lateral error and the
        steering error's square sum."""
        episode = self.episode
        self.trail[np.arange(self.num_envs), self.steps % TRAIL_LENGTH] = np.stack([self.state.x, self.state.y], axis=1)
        episode.workload = workload(record.planar.fx, record.planar.fy, self.tire.mu_max)
        episode.workload_sum += episode.workload
        episode.max_lateral = np.maximum(episode.max_lateral, np.abs(self.lateral))
        episode.steer_error_sum += (self.state.steer_reference - self.state.steer) ** 2

    def step_info(self) -> dict[str, np.ndarray]:
        """Per-step info: the control period `dt`."""
        return {"dt": self.dt_column.copy()}

    # ---------------------------------------------------------------- metrics
    def episode_metrics(self, index: np.ndarray) -> dict[str, np.ndarray]:
        """Reward-independent metrics of rows `index` over the arc section (episode end)."""
        episode = self.episode.take(index)
        sign = self.sign[index]
        time = np.maximum(episode.end_time, 1e-9)
        mean_accel = sign * (episode.end_speed - self.entry_speed[index]) / time
        per_tire = episode.workload_sum / np.maximum(self.steps[index], 1)[:, None]
        oracle_accel = sign * self.oracle["mean_long_accel"][index]
        on_path = episode.max_lateral <= self.config["path_tolerance"]
        scored = episode.completed & on_path  # completed sections never left the lane
        return {
            "mean_long_accel": mean_accel,
            "exit_speed": episode.end_speed,
            "section_time": episode.end_time,
            "section_distance": episode.end_s,
            "max_lateral_error": episode.max_lateral,
            "rms_steer_error": np.sqrt(episode.steer_error_sum / np.maximum(self.steps[index], 1)),
            "mean_workload": per_tire.mean(axis=1),
            "min_workload": per_tire.min(axis=1),
            "off_road": episode.off_road.astype(np.float64),
            "completed": episode.completed.astype(np.float64),
            "oracle_mean_long_accel": oracle_accel,
            "oracle_exit_speed": self.oracle["exit_speed"][index].copy(),
            "oracle_section_time": self.oracle["section_time"][index].copy(),
            "on_path": on_path.astype(np.float64),
            "limit_ratio": np.where(scored, mean_accel / oracle_accel, 0.0),
        }

    def trace_signals(self) -> dict[str, np.ndarray]:
        """True physical signals for plots: not seen by controllers."""
        st = self.state
        record = self.last_record
        zeros = np.zeros((self.num_envs, 4))
        return {
            "time": self.steps * self.dt,
            "arc_length": self.s - self.arc_start,
            "lateral_offset": self.lateral.copy(),
            "speed": self.speed.copy(),
            "yaw_rate": st.yaw_rate.copy(),
            "steer": st.steer.copy(),
            "steer_reference": st.steer_reference.copy(),
            "long_accel": st.ax.copy(),
            "lat_accel": st.ay.copy(),
            "slip": zeros if record is None else record.slip.copy(),
            "slip_angle": zeros if record is None else record.slip_angle.copy(),
            "normal_load": zeros if record is None else record.load.copy(),
            "workload": self.episode.workload.copy(),
            "motor_torque": st.motor_torque.copy(),
        }

    def render_frame(self, i: int) -> np.ndarray:
        from envs.render.cornering import render_frame

        return render_frame(self, i)


def make_task(num_envs: int, kwargs: dict[str, Any]) -> CorneringTask:
    return CorneringTask(num_envs, make_config(kwargs))


class CorneringEnv(TaskEnv):
    """
    ## Description

    The FPEV2-Kanon (four in-wheel motors, Fuse-thesis Tab. 2/3) in a slippery corner
    (Fuse-thesis chapters 5–6, the cornering experiments of Fig. 39–43 and 54–60): it enters
    an arc at V_ref = 6 m/s in steady cornering and must accelerate out of it (`traction`)
    or brake in it (`braking`) as hard as the tires allow while holding the line. Every tire
    already carries lateral force, so a fixed slip ratio on every wheel (the conventional
    method) drives its combined slip past the peak (over-saturation), while the λ-Method's
    variable slip ratio per wheel (eqs. 5-2..5-9) keeps it at its workload limit.

    Physics (`envs.core.vehicles.planar`, docs/design.md#planar-car): a planar four-wheel model (x, y, ψ, v_x,
    v_y, r, four wheel speeds, steering angle); per wheel the slip ratio (eq. 2-15) and slip
    angle from the wheel's contact-point velocity, combined-slip forces from `tire_model`
    (`"lambda_method"`, `"brush"` or `"magic_formula"`, `envs.core.tires.combined_slip`) on the
    μmax of the track segment under the wheel, quasi-static longitudinal and lateral load
    transfer, the wheels' rotational dynamics with the motors' lag and torque/power limits,
    driving resistance (eq. 3-5) and an EPS steering actuator (±`steer_angle_max`, at most
    `steer_rate_max`; ideal, or with `steering_column` a steering column with LuGre
    stick-slip friction and the tires' aligning moment, positioned by the EPS ECU's PID or
    Jeon-2000's adaptive friction compensation, `envs.core.vehicles.steering`). Physics at
    `simulation_frequency` (1 kHz), control at
    `policy_frequency` (500 Hz: slip control of a 1.24 kg m² wheel needs it).

    Track (`envs.core.roads.track`): an approach straight, the arc (radius `radius`, angle
    `arc_angle_deg`, turning `turn`), an exit straight; μmax `mu_max` on the approach and
    the arc, `mu_exit` after it. Its highway-env road network (`envs.highway.track`) is what
    the frames draw.

    ## Action Space

    In the default `action_mode="torque"`: `Box(-1, 1, (5,), float32)`, the four wheel torques
    (FL, FR, RL, RR) as fractions of each motor's torque limit (500 N m front, 530 N m rear;
    negative brakes), and the steering angle command as a fraction of `steer_angle_max`.

    Like highway-env's action types, two abstractions a control engineer gives a learner, built
    from the baselines' own inner loops (`envs.core.control.cornering`, on the measured signals
    the observation shows, noise and float32 rounding included):

    * `action_mode="slip_target"`, `Box(-1, 1, (5,), float32)`: a_i per wheel commands the slip
      ratio λ*_i = a_i·`slip_target_max` (negative brakes), tracked by the env's SRC on every
      wheel (the baselines' `WheelSlipControl`: V_w* from the wheel's measured contact speed, PI
      with a double pole at `slip_control_natural_frequency`, gains at the tire's `lambda_p0`);
      the fifth entry is the steering angle command, as in torque mode.
    * `action_mode="slip_target_path_following"`, `Box(-1, 1, (4,), float32)`: the four slip
      commands only; the env's path follower steers (the baselines' Stanley-type law with
      curvature feedforward, `PathFollower`). The learner is left the λ-Method's question —
      which slip ratio on which wheel — with the steering every baseline uses.

    A slip command of ±λp0/`slip_target_max` on every wheel in the path-following mode is the
    `conventional` baseline's episode, the λ-Method's slip targets are `lambda_method`'s
    (tests/test_cornering_action_modes.py). `previous_action` holds the previous (clipped) wheel
    commands (torques or slip commands) and the steering command applied, the agent's or the
    path follower's, / `steer_angle_max`. Values outside [−1, 1] are clipped; NaN or inf raise
    `ValueError`.

    ## Observation Space

    `Box(-high, high, (26 + K,), float32)`, K = len(`preview_distances`) (5), clipped to the
    bounds; never μmax. Measured signals carry the configured noise. The blocks in vector order
    (an entry is the physical value divided by its scaling, δ_max = `steer_angle_max`, w =
    `lane_width`; `env.observation_layout.decode(obs)` gives the values back by name):

    | Observation | Name | Width | Unit | Scaling | Bound |
    |---|---|---|---|---|---|
    | body velocity v_x (forward) | `forward_velocity` | 1 | m/s | / 10 | ±5 |
    | body velocity v_y (left) | `lateral_velocity` | 1 | m/s | / 2 | ±5 |
    | yaw rate r | `yaw_rate` | 1 | rad/s | 1 | ±5 |
    | wheel rim speeds r_w ω (FL, FR, RL, RR) | `wheel_speed` | 4 | m/s | / 10 | ±5 |
    | steering angle δ | `steer` | 1 | rad | / δ_max | ±1 |
    | measured acceleration a_x (body frame) | `long_accel` | 1 | m/s² | / 9.81 | ±5 |
    | measured acceleration a_y (body frame) | `lat_accel` | 1 | m/s² | / 9.81 | ±5 |
    | lateral offset from the lane centre (left +) | `lateral_offset` | 1 | m | / (w/2) | ±5 |
    | heading error ψ − ψ_lane | `heading_error` | 1 | rad | / 0.5 | ±5 |
    | lane curvature at `preview_distances` ahead (left +) | `curvature_preview` | K | 1/m | / 0.1 | ±5 |
    | slip ratios from the measured speeds (eq. 2-15) | `slip` | 4 | – | 1 | ±1 |
    | slip angles from the measured velocities, yaw rate, δ | `slip_angle` | 4 | rad | / 0.2 | ±5 |
    | scenario direction: +1 traction, −1 braking | `direction` | 1 | – | 1 | ±1 |
    | previous wheel commands (clipped) and steering command / δ_max | `previous_action` | 5 | – | 1 | ±1 |

    ## Rewards

    Per step, with s the arc length, V the speed, V_e the entry speed and L the arc's
    length (each term sums to about 1 over an episode):

    * `reward_progress`: traction (Δs − V_e dt)/L (the distance gained over cruising at the
      entry speed: in sum 1 − section time/cruise time); braking −Δs/L (the stopping
      distance);
    * `reward_accel`: ±ΔV/V_e (speed gained when accelerating, lost when braking);
    * `reward_lateral`: −(V_e dt/L)·(e_y/`path_tolerance`)²;
    * `reward_off_road`: −`off_road_penalty` on leaving the lane;
    * `reward_off_path`: −`off_path_penalty` (default 0) on the step the lateral error first
      exceeds `path_tolerance`, after which the section scores 0 (`limit_ratio`): the metric's
      cliff in the reward, which the quadratic `reward_lateral` only approximates.

    Each is multiplied by its weight keyword; the components are in `info`.

    ## Starting State

    The car at the arc's entry, at `entry_speed`, in steady cornering on the arc (the lateral
    force and yaw-moment balance solved for the tire model with free-rolling wheels,
    `steady_cornering`), zero motor torque; the first observation is noise-free. Radius,
    μmax, entry speed, direction and turn side are drawn per episode from their keywords.

    ## Episode End

    Termination: leaving the lane (|e_y| > `lane_width`/2, `off_road`); traction: the CG
    passes the arc's end; braking: the speed falls to `stop_speed` or the CG passes the arc's
    end. Truncation after `duration` seconds. At the end `info["episode_metrics"]` holds,
    over the section (entry to its end, interpolated inside the last step):
    `mean_long_accel` (±(V_end − V_e)/section time, positive when the scenario's direction
    is served), `exit_speed`, `section_time`, `section_distance`, `max_lateral_error`,
    `rms_steer_error` (the road-wheel angle against the actuator's rate-limited reference:
    0 for the ideal EPS),
    `mean_workload` and `min_workload` (each tire's mean workload η = |F|/(μmax N),
    averaged over the four or their minimum), `off_road`, `completed`, `on_path` (max
    lateral error ≤ `path_tolerance`), the oracle — the friction-circle limit of a point
    mass on the arc, a_x = ±sqrt((μmax g)² − (V²/R)²) − F_DR/M integrated from V_e
    (`envs.core.limits.cornering`): `oracle_mean_long_accel`, `oracle_exit_speed`,
    `oracle_section_time` — and `limit_ratio` = mean_long_accel / oracle_mean_long_accel for
    completed sections driven on the path (0 otherwise). The path condition is what makes
    the oracle a limit: a car that runs wide drives a larger radius than the oracle's and can
    beat it (measured in `traction` with the fixed-slip baseline: 1.1 times the limit's mean
    acceleration 0.27 m wide on the Magic Formula tire, 1.3 times 0.55 m wide on the
    λ-Method tire). Even inside the 0.2 m tolerance the widest circle through the band
    (radius 15 → 16.6 m) lets a point mass reach 1.37 instead of 1.02 m/s²: a controller
    that uses the whole band can score up to about 1.34.

    ## Score

    `SCORE` (`envs.task.Score`, for leaderboards): per episode the limit_ratio itself, 0 for a
    section not completed on the path (the metric's own zero, as a failed maneuver in
    MinimumTime-v0), 1 the friction-circle limit on the centre line; a controller that uses the
    0.2 m path band can pass 1 (up to about 1.34, above). It is not made relative to the
    `conventional` baseline (0 there, 1 at the limit), as the other envs' scores are to theirs:
    the fixed-slip car comes within 0.01 of the limit on most `default` corners (median gap
    0.009 on seeds 1000–1031; it leaves the path on 1 of them), the size of the model's 1 % integration
    accuracy, so on most episodes that score would be the gap over its floor, differences of
    0.01 turned into ±0.5 and an off-path section into −50. Compare with the baselines through
    the leaderboard's probability of improvement. Score `scenario="test"` (held out) for
    generalisation, `default` with seeds from 1000 for the in-distribution test set.

    ## Arguments

    | Keyword | Default | Meaning | Allowed |
    |---|---|---|---|
    | `scenario` | `"default"` | `"default"` (randomised), `"traction"`, `"braking"` (R 15 m, μmax 0.35, V_e 6 m/s, left turn), `"test"` (the held-out test set: R 20–30 m, μmax 0.25–0.35, V_e 5–6.5 m/s) | the listed values |
    | `direction` | `"random"` | `"traction"`, `"braking"` or `"random"` per episode | the listed values |
    | `tire_model` | `"magic_formula"` | `"lambda_method"`, `"brush"`, `"magic_formula"` | the listed values |
    | `vehicle`, `vehicle_params`, `drive` | `"fpev2_kanon"`, None, None | car preset, field overrides, drive layout | presets; fields and ranges: README, car parameters; layouts |
    | `radius` | (12, 20) | arc radius in m, number or (lo, hi); wheelbase/R ≤ 0.8 `steer_angle_max` | [3, 500], or a (lo, hi) pair within |
    | `arc_angle_deg` | 30 | arc angle (the limit car reaches V = sqrt(μmax g R) at its end in `traction`) | [5, 180] |
    | `turn` | `"random"` | `"left"`, `"right"` or `"random"` | the listed values |
    | `mu_max` | (0.35, 0.5) | μmax of the approach and the arc | [0.05, 2], or a (lo, hi) pair within |
    | `mu_exit` | None | μmax of the exit straight (None: as the arc) | `None` or [0.05, 2] |
    | `entry_speed` | (4, 6) | V_e in m/s; for every draw V_e²/R ≤ 0.95 μmax g, and the friction circle must leave ≥ 0.2 m/s² along the path after the driving resistance | [1, 40], or a (lo, hi) pair within |
    | `lambda_p0`, `phi` | 0.16, 0.8 | tire peak slip and stiffness ratio (public tire data) | [0.02, 0.5]; [0.2, 2] |
    | `steer_angle_max`, `steer_rate_max` | 0.35 rad, 1 rad/s | EPS range (Tab. 3) and rate [assumed] | [0.01, 1]; [0.01, 100] |
    | `steering_column` | None | None (ideal EPS), `"pid"` or `"adaptive"`: a LuGre-friction column and its EPS servo | `None` or the listed values |
    | `lane_width` | 4.0 | lane width in m (off road beyond half of it) | [0.5, 50] |
    | `path_tolerance` | 0.2 | largest lateral error of a scored section, m | [0.01, 25] |
    | `approach_length`, `exit_length` | 10, 20 | straights before and after the arc, m | [1, 200] |
    | `preview_distances` | (0, 2, 4, 8, 12) | curvature preview points ahead, m | 1–16 increasing, in [0, 100] |
    | `stop_speed` | 0.5 | speed that ends a braking section, m/s | [0.1, 5] |
    | `duration` | 10 | truncation time, s | [0.1, 120] |
    | `policy_frequency`, `simulation_frequency` | 500, 1000 | control and physics rates in Hz | integer [10, 10000]; integer [100, 50000] |
    | `speed_noise_std`, `yaw_rate_noise_std`, `accel_noise_std` | 0, 0, 0 | Gaussian sensor noise (m/s, rad/s, m/s²) | [0, 10]; [0, 100] |
    | `progress_weight`, `accel_weight`, `lateral_weight`, `off_road_penalty` | 1, 1, 1, 2 | reward weights | [0, 1000]; [0, 1e+06] |
    | `off_path_penalty` | 0 | reward on first leaving the path band (`reward_off_path`) | [0, 1e+06] |
    | `action_mode` | `"torque"` | what an action commands: `"torque"` (four wheel torques / T_max and the steering), `"slip_target"` (four slip ratios λ* = a·`slip_target_max`, tracked by the env's SRC, and the steering) or `"slip_target_path_following"` (the four slip ratios; the env's path follower steers); see Action Space | the listed values |
    | `slip_target_max` | 0.4 | λ* at a = ±1 in the slip-target modes | (0, 0.9) |
    | `slip_control_natural_frequency` | 15.0 | ω_n of the inner SRC's double pole in rad/s (slip-target modes; the baselines') | [1, 100] |

    Invalid or unknown keywords raise `ValueError` naming the key and the allowed values. So do
    combinations the physics cannot run: a corner whose entry leaves too little grip along the
    path, a radius the steering cannot reach, or a car with no steady turn at some corner of the
    `entry_speed` × `radius` × `mu_max` ranges (solved at construction).

    ## Rendering

    `render_mode="rgb_array"` returns highway-env frames (`envs.render.cornering`): the road
    network over friction patches shaded by μmax, the car and its path, and each tire's
    force on its friction circle; `"human"` shows them in a pygame window at `render_fps`
    in simulated time. Headless: `SDL_VIDEODRIVER=offscreen` (`dummy` gives black frames).

    ## Vectorized environment

    `gym.make_vec("chassis/Cornering-v0", num_envs=N, vectorization_mode="vector_entry_point")`
    returns `CorneringVectorEnv`: the same batched core with N rows, same-step autoreset.
    Sub-env i reset with seed s behaves exactly like this env reset with seed s + i.

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 25}
    make_task = staticmethod(make_task)
    car = public_data("car", CAR_DOC)


class CorneringVectorEnv(TaskVectorEnv):
    """Native batched Cornering-v0 (see `CorneringEnv` for the task). Same-step autoreset."""

    make_task = staticmethod(make_task)
    car = public_data("car", CAR_DOC)
