"""chassis/MinimumTime-v0: from (X0, V0) to (Xf, Vf) in minimum time on a friction map."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from envs.batched import TaskEnv, TaskVectorEnv
from envs.car import (
    ACTION_DEFAULTS,
    ACTION_VALIDATORS,
    SLIP_RATE_DEFAULTS,
    SLIP_RATE_VALIDATORS,
    LongitudinalCar,
    check_slip_rate,
)
from envs.car import ACTION_KEYWORDS as CAR_ACTION_KEYWORDS
from envs.config import (
    CAR_DOC,
    VEHICLE_DEFAULTS,
    VEHICLE_VALIDATORS,
    Domain,
    check_memory,
    check_rates,
    choice,
    interval_map,
    number,
    number_or_range,
    optional,
    resolve_config,
    with_domain,
)
from envs.core import rng
from envs.core.batch import BatchState, batch_field
from envs.core.constants import GRAVITY
from envs.core.control.friction_estimation import EstimationSettings, estimate_friction_map, run_duration
from envs.core.limits.minimum_time import bang_bang_plan, braking_limit_curve
from envs.core.roads.surfaces import MU_MAX_RANGE, is_mu_max, map_mu_max, road_from_segments
from envs.core.tires.curves import slip_ratio
from envs.core.vehicles import longitudinal as lon
from envs.task import Block, ObservationLayout, Score, StagedTask, public_data

#: Speed scale of the observation [m/s].
SPEED_SCALE = 20.0
#: Distance scale of the observation [m]: the tracks are 1 to 200 m long, 15 to 40 m by default.
DISTANCE_SCALE = 40.0
#: Distances ahead of the CG at which the prior friction map is previewed [m].
PREVIEW_DISTANCES = tuple(float(d) for d in range(0, 22, 2))
#: Grid step of the oracle's bang-bang integration on the longest track [m] (0.02 % of the
#: Tab. 6/7 times).
ORACLE_STEP = 0.01
#: Uniform draws per episode (always the same count, so streams stay aligned).
EPISODE_DRAWS = 9
#: Episodes generated ahead per row: the estimation runs and oracles of many episodes are
#: computed in one batched call (a run costs ~7,000 steps of fixed overhead whatever the batch
#: size). The pool shrinks with the number of rows so one refill stays near BATCH_EPISODES.
POOL_SIZE = 16
BATCH_EPISODES = 2048
#: Speed drop after the peak that marks a switch to braking [m/s].
SWITCH_DROP = 0.1
#: Estimation runs extend this far past the finish line [m].
ESTIMATION_MARGIN = 1.0
#: Estimated maps of fixed noise-free roads, per process (vehicle, λp0, settings, road) → map.
_ESTIMATES: dict[tuple, tuple[np.ndarray, float]] = {}
METRICS = (
    "t_final",
    "v_final",
    "v_final_error",
    "success",
    "t_switch",
    "distance_short",
    "oracle_t_final",
    "oracle_t_switch",
    "limit_ratio",
)


#: What an action means, so an agent is scored with the values it was trained with: the action mode's keywords
#: and the control rate (how long an action is held, and the period the accelerometer averages over). A policy
#: deciding at 100 Hz on the slip-ratio action learns the maneuver far better than at 500 Hz (docs/results.md).
ACTION_KEYWORDS = (*CAR_ACTION_KEYWORDS, *SLIP_RATE_DEFAULTS, "policy_frequency")
#: Keywords of the slip-target mode only, at the values the native torque mode (the baselines') runs with.
NATIVE_MODE_DEFAULTS = dict(SLIP_RATE_DEFAULTS)

#: The observation, A = number of driven axles (set by the car: `vehicle`, `drive`, `vehicle_params`,
#: which also size the action): an agent is scored on an env built with the values it was trained with.
OBSERVATION = ObservationLayout(
    (
        Block("speed", "vehicle speed V", "m/s", SPEED_SCALE, 5.0),
        Block("wheel_speed", "wheel speed r·ω of each driven axle", "m/s", SPEED_SCALE, 5.0, "A"),
        Block("distance_to_go", "distance to go Xf − X", "m", DISTANCE_SCALE, 5.0),
        Block("accel", "longitudinal acceleration (mean over the control period)", "m/s²", GRAVITY, 5.0),
        Block("target_speed", "target speed at the finish Vf", "m/s", SPEED_SCALE, 5.0),
        Block("slip", "slip ratio of each driven axle, from the measured speeds", "–", 1.0, 1.0, "A"),
        Block("previous_action", "previous (clipped) action", "–", 1.0, 1.0, "A"),
        Block(
            "prior_mu_ahead",
            "prior-map μmax at 0, 2, 4, …, 20 m ahead of the CG",
            "–",
            1.0,
            2.0,
            len(PREVIEW_DISTANCES),
        ),
        Block(
            "prior_braking_limit",
            "braking-limit speed V_lim(X) of the prior map at the CG (`braking_limit_feature=True`)",
            "m/s",
            SPEED_SCALE,
            5.0,
            "B",
        ),
    ),
    sizes={"A": ("vehicle", "drive", "vehicle_params"), "B": ("braking_limit_feature",)},
)


def default_config() -> dict[str, Any]:
    """Every keyword of MinimumTime-v0 with its default (the `default` scenario)."""
    return {
        "scenario": "default",
        **VEHICLE_DEFAULTS,
        "x_final": (15.0, 40.0),
        "v_initial": (1.0, 5.0),
        "v_final": (1.0, 4.0),
        "mu_default": (0.3, 0.5),
        "friction_map": None,
        "patch_probability": 0.7,
        "patch_mu": (0.15, 0.3),
        "patch_start": (5.0, 30.0),
        "patch_length": (3.0, 10.0),
        "lambda_p0": None,
        "prior_map": "estimated",
        "prior_mu": 0.5,
        "policy_frequency": 500,
        "simulation_frequency": 500,
        "time_limit_factor": 2.0,
        "stop_speed": 0.05,
        "speed_weight": 1.0,
        "distance_weight": 1.0,
        "success_tolerance": 0.3,
        "speed_noise_std": 0.0,
        "accel_noise_std": 0.0,
        "reward_shaping": "none",
        "shaping_time_weight": 1.0,
        "shaping_brake_weight": 1.0,
        "braking_limit_feature": False,
        **ACTION_DEFAULTS,
        **SLIP_RATE_DEFAULTS,
    }


SCENARIOS: dict[str, dict[str, Any]] = {
    "default": {},
    # Fuse-thesis Tab. 7: 12 m, μmax 0.27 everywhere, 3 m/s in and out.
    "tab7": {"x_final": 12.0, "v_initial": 3.0, "v_final": 3.0, "mu_default": 0.27, "patch_probability": 0.0},
    # Fuse-thesis Tab. 4: the friction-estimation road (30 m, μmax 0.2 on 15–25 m, 0.5
    # elsewhere); its estimation run (from rest, 1 m/s² ramp to 3 m/s) makes the prior map.
    "tab4": {
        "x_final": 30.0,
        "v_initial": 3.0,
        "v_final": 3.0,
        "mu_default": 0.5,
        "friction_map": ((15.0, 25.0, 0.2),),
    },
    # Fuse-thesis Tab. 6: 30 m, μmax 0.2 on 20–25 m, 0.5 elsewhere, 3 m/s in and out.
    "tab6": {
        "x_final": 30.0,
        "v_initial": 3.0,
        "v_final": 3.0,
        "mu_default": 0.5,
        "friction_map": ((20.0, 25.0, 0.2),),
    },
    # Held-out test distribution (train on `default`): longer tracks (40–80 m: higher peak
    # speeds, a later switch to braking and a braking-limit curve over more of the map) and
    # lower-μ patches (μmax 0.08–0.15 against 0.15–0.3: the braking distance across a patch
    # doubles or more), placed over the longer tracks, up to 20 m long and in 90 % of the
    # episodes. Car and prior as in `default` (the car sets the spaces).
    "test": {
        "x_final": (40.0, 80.0),
        "patch_probability": 0.9,
        "patch_mu": (0.08, 0.15),
        "patch_start": (10.0, 60.0),
        "patch_length": (5.0, 20.0),
    },
}

#: The leaderboard's per-episode score (envs.task.Score): 0 = `bang_bang_uniform` on the same episode, 1 = the
#: oracle's time. A failed maneuver has limit_ratio 0 (never NaN), the lowest value.
SCORE = Score(
    "limit_ratio",
    None,
    1.0,
    floor=0.02,
    reference_value=0.0,
    why="limit_ratio is already the share of the optimum reached: 1 is the bang-bang optimum on the true map, 0 a "
    "failed maneuver, which is what bang_bang_uniform (the thesis' method without friction estimation, braking too "
    "late wherever μmax is below its 0.5 guess) gives on nearly every episode. With that baseline as 0 per episode, "
    "the rare episode it finishes (ratio ≈ 0.98) left the floor as the span: a failing agent scored −49 there.",
)


def _mu(key: str, value: Any, item: Any) -> float:
    if not is_mu_max(item):
        raise ValueError(f"{key}={value!r} is invalid: mu_max {item!r} must be a number in {list(MU_MAX_RANGE)}")
    return float(item)


MAP_EXAMPLES = (((15.0, 25.0, 0.2),), ((0.0, 5.0, 0.05), (5.0, 200.0, 1.5)))
_mu_map = interval_map(_mu, "mu_max", examples=MAP_EXAMPLES)


def _prior(key: str, value: Any) -> Any:
    if isinstance(value, str):
        return choice(("estimated", "true", "uniform"))(key, value)
    if value is None:
        raise ValueError(
            f"{key}=None is invalid: expected 'estimated', 'true', 'uniform' or a list of (x_start, x_end, mu_max)"
        )
    return _mu_map(key, value)


with_domain(_prior, Domain("examples", examples=("estimated", "true", "uniform", *MAP_EXAMPLES)))


VALIDATORS = {
    "scenario": choice(tuple(SCENARIOS)),
    **VEHICLE_VALIDATORS,
    "x_final": number_or_range(1.0, 200.0),
    "v_initial": number_or_range(0.5, 30.0),
    "v_final": number_or_range(0.5, 30.0),
    "mu_default": number_or_range(0.05, 1.5),
    "friction_map": _mu_map,
    "patch_probability": number(0.0, 1.0),
    "patch_mu": number_or_range(0.05, 1.5),
    "patch_start": number_or_range(-200.0, 200.0),
    "patch_length": number_or_range(0.0, 200.0),
    "lambda_p0": optional(number(0.02, 0.5)),
    "prior_map": _prior,
    "prior_mu": number(0.05, 1.5),
    "policy_frequency": number(10, 10000, integer=True),
    "simulation_frequency": number(100, 50000, integer=True),
    "time_limit_factor": number(1.0, 100.0),
    "stop_speed": number(0.0, 5.0),
    "speed_weight": number(0.0, 1e3),
    "distance_weight": number(0.0, 1e3),
    "success_tolerance": number(0.0, 10.0),
    "speed_noise_std": number(0.0, 10.0),
    "accel_noise_std": number(0.0, 10.0),
    "reward_shaping": choice(("none", "oracle")),
    "shaping_time_weight": number(0.0, 1e3),
    "shaping_brake_weight": number(0.0, 1e3),
    "braking_limit_feature": choice((False, True)),
    **ACTION_VALIDATORS,
    **SLIP_RATE_VALIDATORS,
}


#: Episode metrics that are NaN in a documented case (all others are always finite).
MAY_BE_NAN = {
    "t_final": "the car did not reach Xf (stopped short or ran out of time)",
    "v_final": "as t_final",
    "v_final_error": "as t_final",
    "t_switch": "the speed never fell 0.1 m/s below its peak",
}


def make_config(kwargs: dict[str, Any]) -> dict[str, Any]:
    """Validated configuration of MinimumTime-v0 (defaults ← scenario ← kwargs)."""
    config = resolve_config("MinimumTime-v0", default_config(), VALIDATORS, SCENARIOS, kwargs)
    check_rates("MinimumTime-v0", config)
    check_slip_rate("MinimumTime-v0", config)
    if config["stop_speed"] >= config["v_initial"][0]:
        raise ValueError(
            f"MinimumTime-v0: stop_speed={config['stop_speed']} is invalid: "
            f"it must be below v_initial {config['v_initial']}"
        )
    return config


@dataclass
class Episodes(BatchState):
    """Episode specifications, one per row: the targets, the true road and the prior map (rows
    x_start, x_end, μmax of K true and Kp prior segments; μmax elsewhere) and the oracle's times.
    With reward_shaping="oracle" also the oracle's time t*(X) and the true braking-limit curve V_lim(X)
    on its grid (G points from 0 to Xf; a single unused 0 otherwise, so the default costs no memory); with
    braking_limit_feature=True the prior map's braking-limit curve on the same grid (else a single 0).
    Drawn ahead of use in pools; the task's `episode` holds each row's current one."""

    x_final: np.ndarray = batch_field(fill=1.0)
    v_initial: np.ndarray = batch_field(fill=1.0)
    v_final: np.ndarray = batch_field(fill=1.0)
    true_segments: np.ndarray = batch_field(("true", 3))
    true_default: np.ndarray = batch_field(fill=1.0)
    prior_segments: np.ndarray = batch_field(("prior", 3))
    prior_default: np.ndarray = batch_field(fill=1.0)
    oracle_t_final: np.ndarray = batch_field(fill=1.0)
    oracle_t_switch: np.ndarray = batch_field(fill=1.0)
    oracle_time: np.ndarray = batch_field(("grid",))
    oracle_limit: np.ndarray = batch_field(("grid",))
    prior_limit: np.ndarray = batch_field(("prior_grid",))


@dataclass
class Progress(BatchState):
    """Per-episode state besides the car's: the last command, the slip loop's integrator
    (action_mode="slip_target"), the finish-line crossing (time and speed, NaN but on the step that
    crosses), the peak speed so far with its time (t_switch) and the shaping potential Φ of the
    current state (reward_shaping="oracle")."""

    previous_action: np.ndarray = batch_field(("axles",))
    slip_integral: np.ndarray = batch_field(("axles",))
    t_final: np.ndarray = batch_field(fill=np.nan)
    v_cross: np.ndarray = batch_field(fill=np.nan)
    v_peak: np.ndarray = batch_field()
    t_peak: np.ndarray = batch_field()
    potential: np.ndarray = batch_field()


@dataclass
class PeriodRecord:
    """What one control period did: the car's record and the finish line's crossing."""

    car: lon.StepRecord
    t_prev: np.ndarray  # time at the period's start [s]
    crossed: np.ndarray  # the CG crossed Xf during the period
    stalled: np.ndarray  # stopped short: V < stop_speed before the line
    fraction: np.ndarray  # part of the period before the line, in [0, 1]
    v_cross: np.ndarray  # speed at the line, interpolated (NaN if not crossed)


class MinimumTimeTask(LongitudinalCar, StagedTask):
    """Batched task logic of MinimumTime-v0; the single env is a batch of one."""

    def __init__(self, num_envs: int, config: dict[str, Any]):
        super().__init__(num_envs, config)
        vehicle = self.car
        self.lambda_p0 = vehicle.lambda_p0 if config["lambda_p0"] is None else config["lambda_p0"]
        self.estimation = EstimationSettings()
        # The oracle's grid: ORACLE_STEP on the longest track the config allows (fixed, so an
        # episode's oracle does not depend on the others generated with it).
        self.oracle_points = int(np.ceil(config["x_final"][1] / ORACLE_STEP)) + 1

        fixed = config["friction_map"]
        self.n_true = max(1, len(fixed) if fixed is not None else 1)
        prior = config["prior_map"]
        if prior == "estimated":
            x_end = config["x_final"][1] + ESTIMATION_MARGIN + vehicle.l_front
            self.n_prior = (
                int((run_duration(x_end, self.estimation) - self.estimation.dt) * self.estimation.frequency) + 1
            )
        elif prior == "true":
            self.n_prior = self.n_true
        else:
            self.n_prior = max(1, len(prior) if isinstance(prior, tuple) else 1)

        n = num_envs
        # At least two per row: with one, a row finishing early triggers a refill for itself
        # alone, and a run's fixed cost (~2 s) would be paid per episode.
        self.pool_size = int(np.clip(BATCH_EPISODES // n, 2, POOL_SIZE))
        # Keyword-sized memory per row: its episode pool and history of maps, the oracle grid.
        self.braking_limit_feature = config["braking_limit_feature"]
        curves = 2 + int(self.braking_limit_feature)  # the oracle's two, the prior map's braking limit
        row_bytes = 8.0 * (2 * self.pool_size + 2) * (3 * (self.n_true + self.n_prior) + curves * self.oracle_points)
        check_memory("MinimumTime-v0", ("x_final", "friction_map", "prior_map", "braking_limit_feature"), row_bytes, n)
        top = max(config["v_initial"][1], config["v_final"][1], self.estimation.speed_hold)
        self.check_drivable("MinimumTime-v0", np.linspace(0.5, top, 12), "v_initial, v_final, the estimation run")
        self.shaping = config["reward_shaping"] != "none"
        self.episode = Episodes.zeros(
            n,
            true=self.n_true,
            prior=self.n_prior,
            grid=self.oracle_points if self.shaping else 1,
            prior_grid=self.oracle_points if self.braking_limit_feature else 1,
        )
        self.road = road_from_segments(self.episode.true_segments, self.episode.true_default, self.lambda_p0)
        self.max_steps = np.ones(n, dtype=np.int64)  # per row: the time limit depends on the oracle
        self.episode_streams = rng.seed_states(np.arange(n))
        self.noise_streams = rng.seed_states(np.arange(n))
        self.pools: list[list[Episodes]] = [[] for _ in range(n)]  # of single rows (Episodes.take(k))
        # Per row: the seed's stream state and the episodes generated since (None once more
        # than a pool), for replaying a reseed with the same seed.
        self.seed_state: list[int | None] = [None] * n
        self.history: list[list[Episodes] | None] = [None] * n
        self.steps = np.zeros(n, dtype=np.int64)
        self.progress = Progress.zeros(n, axles=self.n_axles)
        self.preview = np.asarray(PREVIEW_DISTANCES)
        self.observation_layout = OBSERVATION.resolve(A=self.n_axles, B=int(self.braking_limit_feature))
        self.obs = self.observation_layout.zeros(n)
        self.single_action_space = spaces.Box(-1.0, 1.0, (self.n_axles,), np.float32)
        self.single_observation_space = self.observation_layout.space()
        self.primary_metric = SCORE.primary
        ranges = ("x_final", "mu_default")
        self.fixed_road = all(config[k][0] == config[k][1] for k in ranges) and (
            config["friction_map"] is not None or config["patch_probability"] == 0.0
        )

    # ---------------------------------------------------------------- episodes
    def seed(self, index: np.ndarray, seeds: np.ndarray) -> None:
        """Row i's episodes come from its episode stream, its sensor noise from a second stream
        (so how many episodes are generated ahead never changes what a row sees).

        Reseeding a row with the seed it already had replays the episodes generated since
        (when they fit in one pool): periodic evaluations and scoreboards reuse the same
        seeds, and need not repeat the estimation runs."""
        states = rng.seed_states(seeds)
        self.noise_streams[index] = rng.seed_states(seeds + (1 << 40))
        for i, state in zip(index, states):
            if self.seed_state[i] == int(state) and self.history[i] is not None:
                self.pools[i] = list(self.history[i])
                continue
            self.episode_streams[i] = state
            self.seed_state[i] = int(state)
            self.pools[i], self.history[i] = [], []

    def _refill(self) -> None:
        """Top up every row's pool to pool_size episodes, all generated in one batch."""
        rows, draws = [], []
        for i in range(self.num_envs):
            missing = self.pool_size - len(self.pools[i])
            if missing <= 0:
                continue
            stream, u = rng.uniform(self.episode_streams[i : i + 1], missing * EPISODE_DRAWS)
            self.episode_streams[i] = stream[0]
            rows += [i] * missing
            draws.append(u.reshape(missing, EPISODE_DRAWS))
        if not rows:
            return
        episodes = self.generate(np.concatenate(draws))
        for k, i in enumerate(rows):
            episode = episodes.take(k)  # one row; pools and history share it, nothing writes to it
            self.pools[i].append(episode)
            history = self.history[i]
            if history is not None:
                history.append(episode)
                self.history[i] = history if len(history) <= self.pool_size else None

    def generate(self, u: np.ndarray) -> Episodes:
        """Episode specifications from uniform draws u (M, EPISODE_DRAWS): road, targets,
        prior map (the estimation run when prior_map="estimated") and the oracle."""
        cfg = self.config
        m = u.shape[0]
        x_final = rng.draw(cfg["x_final"], u[:, 0])
        v_initial = rng.draw(cfg["v_initial"], u[:, 1])
        v_final = rng.draw(cfg["v_final"], u[:, 2])
        true_default = rng.draw(cfg["mu_default"], u[:, 3])
        segments = np.zeros((m, self.n_true, 3))
        if cfg["friction_map"] is not None:
            segments[:] = np.asarray(cfg["friction_map"])
        else:
            start = rng.draw(cfg["patch_start"], u[:, 5])
            present = u[:, 4] < cfg["patch_probability"]
            segments[:, 0, 0] = np.where(present, start, 0.0)  # an absent patch is empty: [0, 0)
            segments[:, 0, 1] = np.where(present, start + rng.draw(cfg["patch_length"], u[:, 6]), 0.0)
            segments[:, 0, 2] = np.where(present, rng.draw(cfg["patch_mu"], u[:, 7]), 0.0)
        road = road_from_segments(segments, true_default, self.lambda_p0)
        plan = bang_bang_plan(road, self.car, np.zeros(m), v_initial, x_final, v_final, n_points=self.oracle_points)
        # A start above the braking-limit curve cannot meet the target: start at 90 % of it.
        if not plan.feasible.all():
            v_initial = np.where(plan.feasible, v_initial, 0.9 * self._limit_at_start(road, x_final, v_final))
            plan = bang_bang_plan(road, self.car, np.zeros(m), v_initial, x_final, v_final, n_points=self.oracle_points)
        prior_segments, prior_default = self._prior(segments, true_default, x_final, u[:, 8])
        # The shaping potential's curves, kept per episode so a step only interpolates them.
        curves = (plan.t_path, plan.v_limit) if self.shaping else (np.zeros((m, 1)), np.zeros((m, 1)))
        prior_limit = np.zeros((m, 1))
        if self.braking_limit_feature:  # the bang-bang baselines' curve, on the oracle's grid
            prior_road = road_from_segments(prior_segments, prior_default, self.lambda_p0)
            _, prior_limit = braking_limit_curve(
                prior_road, self.car, np.zeros(m), x_final, v_final, self.oracle_points
            )
        return Episodes(
            x_final=x_final,
            v_initial=v_initial,
            v_final=v_final,
            true_segments=segments,
            true_default=true_default,
            prior_segments=prior_segments,
            prior_default=prior_default,
            oracle_t_final=plan.t_final,
            oracle_t_switch=plan.t_switch,
            oracle_time=curves[0],
            oracle_limit=curves[1],
            prior_limit=prior_limit,
        )

    def _limit_at_start(self, road: Any, x_final: np.ndarray, v_final: np.ndarray) -> np.ndarray:
        return braking_limit_curve(road, self.car, np.zeros_like(x_final), x_final, v_final, self.oracle_points)[1][
            :, 0
        ]

    def _prior(
        self, segments: np.ndarray, mu_default: np.ndarray, x_final: np.ndarray, u_noise: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The map the driver believes: true, uniform, explicit or estimated."""
        prior = self.config["prior_map"]
        m = segments.shape[0]
        if prior == "true":
            return segments.copy(), mu_default.copy()
        if prior == "estimated":
            return self._estimate(segments, mu_default, x_final, u_noise)
        out = np.zeros((m, self.n_prior, 3))
        if isinstance(prior, tuple):
            out[:] = np.asarray(prior)
        return out, np.full(m, self.config["prior_mu"])

    def _estimate(
        self, segments: np.ndarray, mu_default: np.ndarray, x_final: np.ndarray, u_noise: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Estimation runs (docs/design.md#friction-estimation) for episodes, batched. A fixed noise-free road (tab6,
        tab7) gives the same map every time: it is estimated once per process."""
        # Every run covers the longest track the config allows, so a row's map depends only on
        # its own road, never on the other episodes of the batch.
        x_end = np.full(len(x_final), self.config["x_final"][1] + ESTIMATION_MARGIN + self.car.l_front)
        if self.fixed_road and not self._noisy:
            key = (
                self.car,
                self.lambda_p0,
                self.estimation,
                segments[0].tobytes(),
                float(mu_default[0]),
                float(x_end[0]),
            )
            if key not in _ESTIMATES:
                found, default = self._run_estimation(segments[:1], mu_default[:1], x_end[:1], None)
                _ESTIMATES[key] = (found[0], float(default[0]))
            found, default = _ESTIMATES[key]
            return np.repeat(found[None], len(x_final), axis=0), np.full(len(x_final), default)
        streams = rng.seed_states((u_noise * 2**52).astype(np.int64)) if self._noisy else None
        return self._run_estimation(segments, mu_default, x_end, streams)

    def _run_estimation(
        self, segments: np.ndarray, mu_default: np.ndarray, x_end: np.ndarray, streams: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Estimation runs in chunks of at most BATCH_EPISODES roads (a run keeps its samples)."""
        found = np.zeros((len(x_end), self.n_prior, 3))
        default = np.zeros(len(x_end))
        for chunk in np.array_split(np.arange(len(x_end)), -(-len(x_end) // BATCH_EPISODES)):
            road = road_from_segments(segments[chunk], mu_default[chunk], self.lambda_p0)
            estimate, _ = estimate_friction_map(
                road,
                self.car,
                float(np.max(x_end)),
                self.estimation,
                *self.noise,
                streams=None if streams is None else streams[chunk],
                lambda_p0=self.lambda_p0,
            )
            found[chunk, : estimate.segments.shape[1]] = estimate.segments
            default[chunk] = estimate.mu_default
        # A run that trusted no sweep (sensor noise that keeps the measured speed below the
        # estimator's min_speed) knows nothing of the road: that driver falls back on the
        # uniform prior `prior_mu`, as with prior_map="uniform".
        blind = ~np.isfinite(default)
        found[blind, :, 2] = np.where(found[blind, :, 1] > found[blind, :, 0], self.config["prior_mu"], 0.0)
        default[blind] = self.config["prior_mu"]
        return found, default

    # ---------------------------------------------------------------- reset
    def reset(self, index: np.ndarray) -> None:
        """Start the next episode of each row in `index` (generating more when a pool is empty)."""
        if any(not self.pools[i] for i in index):
            self._refill()
        for i in index:
            self.episode.assign(i, self.pools[i].pop(0))
        episode = self.episode
        self.road = road_from_segments(episode.true_segments, episode.true_default, self.lambda_p0)
        time_limit = self.config["time_limit_factor"] * episode.oracle_t_final[index] + 1.0
        self.max_steps[index] = np.ceil(time_limit / self.dt).astype(np.int64)
        self.state.set_rolling(index, episode.v_initial[index], self.arrays.radius)
        self.steps[index] = 0
        self.progress.clear(index)
        self.progress.v_peak[index] = episode.v_initial[index]
        if self.shaping:
            self.progress.potential[index] = np.add(*self.potential(index))
        self.observe(index, None)

    # ---------------------------------------------------------------- step stages
    def advance(self, action: np.ndarray) -> PeriodRecord:
        """Motor commands → physics substeps; where the CG crossed the finish line or stopped."""
        x_prev, v_prev = self.state.position, self.state.speed
        t_prev = self.steps * self.dt
        car, self.progress.slip_integral, self.noise_streams = self.drive(
            action, self.progress.slip_integral, self.road, self.noise_streams
        )
        x_new, v_new = self.state.position, self.state.speed
        x_final = self.episode.x_final
        crossed = x_new >= x_final
        fraction = np.clip((x_final - x_prev) / np.maximum(x_new - x_prev, 1e-12), 0.0, 1.0)
        self.progress.previous_action = action
        return PeriodRecord(
            car=car,
            t_prev=t_prev,
            crossed=crossed,
            stalled=~crossed & (v_new < self.config["stop_speed"]),
            fraction=fraction,
            v_cross=np.where(crossed, v_prev + fraction * (v_new - v_prev), np.nan),
        )

    def potential(self, index: Any = slice(None)) -> tuple[np.ndarray, np.ndarray]:
        """The shaping potential Φ = Φ_time + Φ_brake of rows `index` in their current state, in s
        (reward_shaping="oracle"; see the env's Rewards section). Reads the true map through the
        oracle's curves: reward only, never the observation.

        Φ_time = −shaping_time_weight·(t*(Xf) − t*(X)), the oracle's time still to go from X; Φ_brake =
        −shaping_brake_weight·speed_weight·(√(Vf² + max(0, V² − V_lim(X)²)) − Vf), the speed error at
        the line of full braking from (X, V) on the true map when the excess of V² over the curve is kept."""
        episode = self.episode
        speed = self.state.speed[index]
        times = episode.oracle_time[index]
        t_here = self.on_grid(times, index)
        v_limit = self.on_grid(episode.oracle_limit[index], index)
        time_part = -self.config["shaping_time_weight"] * (times[:, -1] - t_here)
        v_final = episode.v_final[index]
        excess = np.maximum(speed * speed - v_limit * v_limit, 0.0)
        arrival_error = np.sqrt(v_final * v_final + excess) - v_final
        brake_part = -self.config["shaping_brake_weight"] * self.config["speed_weight"] * arrival_error
        return time_part, brake_part

    def on_grid(self, curve: np.ndarray, index: Any) -> np.ndarray:
        """A curve of rows `index` on their oracle grid (G points, 0 to Xf) at the CG's position: linear
        interpolation, clamped at the grid's ends."""
        last = self.oracle_points - 1
        k = np.clip(self.state.position[index] / self.episode.x_final[index] * last, 0.0, last)
        low = np.minimum(k.astype(np.int64), last - 1)
        w = k - low
        rows = np.arange(len(k))
        return (1.0 - w) * curve[rows, low] + w * curve[rows, low + 1]

    def reward_terms(self, action: np.ndarray, record: PeriodRecord) -> dict[str, np.ndarray]:
        """−dt (the part before the line on the finishing step); the terminal penalty at the end;
        with reward_shaping="oracle" the shaping Φ(s') − Φ(s), Φ(s') = 0 on the step that ends."""
        crossed, stalled = record.crossed, record.stalled
        ended = crossed | stalled | (self.steps >= self.max_steps)  # terminated or truncated
        v_final = self.episode.v_final
        distance_left = np.maximum(self.episode.x_final - self.state.position, 0.0)
        speed_error = np.abs(np.where(crossed, record.v_cross, self.state.speed) - v_final)
        terminal = np.where(
            ended,
            -self.config["speed_weight"] * np.where(stalled, v_final, speed_error)
            - self.config["distance_weight"] * distance_left,
            0.0,
        )
        terms = {"reward_time": -np.where(crossed, record.fraction, 1.0) * self.dt, "reward_terminal": terminal}
        if self.shaping:
            # The episode's end is absorbing with potential 0 (Ng et al.'s condition), so the episode's
            # shaping sums to −Φ(s0) whatever the policy does: the returns shift by a constant per episode.
            following = np.where(ended, 0.0, np.add(*self.potential()))
            terms["reward_shaping"] = following - self.progress.potential
            self.progress.potential = following
        return terms

    def terminated(self, record: PeriodRecord) -> np.ndarray:
        return record.crossed | record.stalled

    def observe(self, index: Any, record: PeriodRecord | None) -> None:
        """Sensors and the prior-map preview → scaled observation rows. Noise is drawn for all
        rows on steps; the observation returned by reset (record None) is noise-free."""
        reset = record is None
        accel = np.zeros(len(index)) if reset else record.car.mean_accel
        speed, wheel, accel, self.noise_streams = self.sensors(index, accel, self.noise_streams, reset)
        position = self.state.position[index]
        episode = self.episode
        values = dict(
            speed=speed,
            wheel_speed=wheel,
            distance_to_go=episode.x_final[index] - position,
            accel=accel,
            target_speed=episode.v_final[index],
            slip=slip_ratio(wheel, speed[:, None]),
            previous_action=self.progress.previous_action[index],
            prior_mu_ahead=map_mu_max(
                episode.prior_segments[index], episode.prior_default[index], position[:, None] + self.preview
            ),
        )
        if self.braking_limit_feature:
            values["prior_braking_limit"] = self.on_grid(episode.prior_limit[index], index)
        self.observation_layout.write(self.obs, index, **values)

    def accumulate(self, record: PeriodRecord) -> None:
        """The peak speed and its time; the crossing's time and speed (NaN unless this step crossed)."""
        progress = self.progress
        speed = self.state.speed
        faster = speed > progress.v_peak
        progress.v_peak = np.where(faster, speed, progress.v_peak)
        progress.t_peak = np.where(faster, record.t_prev + self.dt, progress.t_peak)
        progress.t_final = np.where(record.crossed, record.t_prev + record.fraction * self.dt, np.nan)
        progress.v_cross = record.v_cross

    # ---------------------------------------------------------------- info and metrics
    def step_info(self) -> dict[str, np.ndarray]:
        """What every controller may read: the prior map and the targets (not the true map)."""
        episode = self.episode
        return {
            "dt": self.dt_column.copy(),
            "prior_map": episode.prior_segments.copy(),
            "prior_mu_default": episode.prior_default.copy(),
            "x_final": episode.x_final.copy(),
            "v_final_target": episode.v_final.copy(),
        }

    def episode_metrics(self, index: np.ndarray) -> dict[str, np.ndarray]:
        """Reward-independent metrics in physical units for rows `index` (episode end)."""
        progress, episode = self.progress.take(index), self.episode.take(index)
        t_final, v_final = progress.t_final, progress.v_cross
        finished = np.isfinite(t_final)
        error = np.abs(v_final - episode.v_final)
        success = finished & (error <= self.config["success_tolerance"])
        end_speed = np.where(np.isfinite(v_final), v_final, self.state.speed[index])
        return {
            "t_final": t_final,
            "v_final": v_final,
            "v_final_error": error,
            "success": success.astype(np.float64),
            # The switch from traction to braking is where the speed peaks (as in the oracle);
            # NaN when the car never slowed down by SWITCH_DROP after its peak.
            "t_switch": np.where(progress.v_peak - end_speed > SWITCH_DROP, progress.t_peak, np.nan),
            "distance_short": np.maximum(episode.x_final - self.state.position[index], 0.0),
            "oracle_t_final": episode.oracle_t_final,
            "oracle_t_switch": episode.oracle_t_switch,
            # Only a maneuver that meets the terminal condition is comparable with the oracle
            # (full throttle "beats" it by crossing the line at twice the target speed).
            "limit_ratio": np.where(success, episode.oracle_t_final / np.where(finished, t_final, 1.0), 0.0),
        }

    def render_frame(self, i: int) -> np.ndarray:
        from envs.render.minimum_time import render_frame

        return render_frame(self, i)


def make_task(num_envs: int, kwargs: dict[str, Any]) -> MinimumTimeTask:
    return MinimumTimeTask(num_envs, make_config(kwargs))


class MinimumTimeEnv(TaskEnv):
    """
    ## Description

    Minimum-time straight-line maneuver of the in-wheel-motor FPEV2-Kanon (Fuse-thesis §4,
    docs/design.md#minimum-time): from (X0 = 0, V0) reach the finish line Xf at speed Vf as early as
    possible, on a road whose maximum friction μmax(X) changes along the way. The optimum
    with an ideal force limit |F_all| ≤ μmax(X) M g is bang-bang: full traction until the
    state meets the braking-limit curve V_lim(X) (full braking backwards from (Xf, Vf)), then
    full braking. The car only knows a *prior* map of μmax(X): the thesis builds it by a first
    run with a sinusoidal slip-ratio excitation and a driving force observer (DFO, eq. 3-7,
    `prior_map="estimated"`, the default); without it (a uniform μ = 0.5 guess) the car brakes
    too late on a low-μ patch and arrives too fast.

    Physics (envs.core, as in Traction-v0): per-wheel rotational dynamics, Magic Formula tires
    with peak μmax at slip λp0 (0.16), motor torque and power limits with a 5 ms lag, load
    transfer (eqs. 4-4, 4-5) and driving resistance (eq. 3-5, Tab. 6: a = 109 N, c = 0.602).

    ## Action Space

    `Box(-1, 1, (A,), float32)`, A = number of driven axles (2 for the 4WD FPEV2-Kanon). In the
    default `action_mode="torque"`: the torque of both wheels of each driven axle as a fraction of
    the motor torque limit; negative values brake. Values outside [−1, 1] are clipped; NaN or inf
    raise `ValueError`.

    `action_mode="slip_target"` (like highway-env's action types: the abstraction a control engineer
    gives a learner): a ∈ [−1, 1] per driven axle commands the slip ratio λ* = a·`slip_target_max`
    (negative: braking slip), and the env's inner slip ratio control loop tracks it at the control
    rate: Traction-v0's `src` baseline's law (`envs.core.control.slip_control.src_torque`: V_w* = V/(1 − λ*)
    driving, V(1 + λ*) braking, PI with gains for a double pole at `slip_control_natural_frequency`
    on the adhesion inertia at the car's λp0, ζ = 1, conditional-integration anti-windup) on the
    measured speed and wheel speeds exactly as the observation shows them (sensor noise and float32
    rounding included), its integrator per row and episode (cleared at reset). Its torque / T_max
    then goes through the same motor limits, lag and physics; a = −0.16/0.4 brakes at λ* = −0.16
    (tests/test_action_modes.py). `previous_action` is then the previous slip command a. The
    baselines act on torques and refuse an env in this mode.

    ## Observation Space

    `Box(-high, high, (4 + 3A + 11 + B,), float32)`, clipped to the bounds below, A = number of driven
    axles as in the action, B = 1 with `braking_limit_feature=True`, else 0. What the car's sensors give
    (optional Gaussian noise on speeds and acceleration), the targets and the prior map ahead; never the true
    road. The blocks in vector order (an entry is the physical value divided by its scaling;
    `env.observation_layout.decode(obs)` gives the values back by name):

    | Observation | Name | Width | Unit | Scaling | Bound |
    |---|---|---|---|---|---|
    | vehicle speed V | `speed` | 1 | m/s | / 20 | ±5 |
    | wheel speed r·ω of each driven axle | `wheel_speed` | A | m/s | / 20 | ±5 |
    | distance to go Xf − X | `distance_to_go` | 1 | m | / 40 | ±5 |
    | longitudinal acceleration (mean over the control period) | `accel` | 1 | m/s² | / 9.81 | ±5 |
    | target speed at the finish Vf | `target_speed` | 1 | m/s | / 20 | ±5 |
    | slip ratio of each driven axle, from the measured speeds | `slip` | A | – | 1 | ±1 |
    | previous (clipped) action | `previous_action` | A | – | 1 | ±1 |
    | prior-map μmax at 0, 2, 4, …, 20 m ahead of the CG | `prior_mu_ahead` | 11 | – | 1 | ±2 |
    | braking-limit speed V_lim(X) of the prior map at the CG (`braking_limit_feature=True`) | `prior_braking_limit` | B | m/s | / 20 | ±5 |

    The preview `prior_mu_ahead` comes from the *prior* map, never from the true one unless
    `prior_map="true"`. So does `prior_braking_limit`: the highest speed at the CG from which full braking
    (the oracle's force limit μmax M g, with the driving resistance) on the prior map still reaches Vf at Xf, the
    curve the bang-bang baselines switch on (`envs.core.limits.minimum_time.braking_limit_curve`, integrated once
    per episode on the oracle's grid of at most 1 cm and interpolated at X). It adds no knowledge, only what the
    driver could compute from `info["prior_map"]` and the targets: a feature a control engineer gives a learner,
    so that the switch from traction to braking is a comparison of two inputs instead of a backward integration
    the policy must learn.

    Rates. Control and physics run at 500 Hz (2 ms), not a 10 ms period, for the reason
    given in Traction-v0: the thesis' SRC gains ring or go unstable at 10 ms once a wheel
    slides. An episode is therefore 1,000–3,000 steps long; the agents' configs discount
    with γ = 0.999 and explore with gSDE (configs/ppo.yml).

    ## Rewards

    −dt per step (`info["reward_time"]`; on the finishing step only the part of the step
    before the line), so the return is −t_final. When the episode ends,
    `info["reward_terminal"]` = −`speed_weight`·|V − Vf| (1 s per m/s by default: an error of
    0.3 m/s costs as much as 0.3 s) − `distance_weight`·(distance still to go) (1 s per m); a
    car that stops short is charged `speed_weight`·Vf plus the distance.

    With `reward_shaping="oracle"` a third term `info["reward_shaping"]` = Φ(s') − Φ(s) is added:
    potential-based shaping (Ng, Harada & Russell 1999) with γ = 1 in the shaping term, Φ in seconds
    from the *true* map (the oracle's curves, kept per episode on its 1 cm grid; reward only: the
    observation, the other terms and the metrics do not change):

        Φ(X, V) = −w_t·(t*(Xf) − t*(X)) − w_b·speed_weight·(√(Vf² + max(0, V² − V_lim(X)²)) − Vf)

    with w_t = `shaping_time_weight`, w_b = `shaping_brake_weight`, t*(X) the oracle's time at X
    (traction arc, then braking arc) and V_lim(X) the true braking-limit curve. The time part
    makes the time reward per step −dt + t*(X') − t*(X): about 0 at the oracle's pace, negative
    when slower; being ahead of it takes a speed above the curve. The braking part is the speed
    error at the line of full braking from (X, V) when the excess of V² over the curve is kept
    (exactly so for a deceleration that does not depend on speed; driving resistance sheds a
    little more): with w_b = 1 it is the share of the terminal speed penalty that has already
    become certain, charged on the step the car passes the curve rather than at the line (at the
    line V_lim = Vf, so it is `speed_weight`·(V − Vf) for an overspeed). The step that ends the
    episode (terminated or truncated) takes Φ(s') = 0, so an episode's shaping sums to −Φ(s0) =
    w_t·`oracle_t_final` whatever the policy does (a start lies on or below the curve): every
    return moves by the same constant per episode, and with γ = 1 the optimal policy is
    unchanged. Under the configs' γ = 0.999 it is near-invariant: the shaping differs from the
    invariant γΦ(s') − Φ(s) by the reward (1 − γ)Φ(s'), 0.1 % of Φ per step, ≤ 0 and rising
    toward the line and below the curve, i.e. pushing the way the objective does, but not
    zero. The oracle is a point mass; a real car's axles meet a patch edge about a metre before
    or after its CG, so `bang_bang_true_map`, which finishes, is charged up to 0.4 s for a while
    around a patch (`tab6`) and refunded once past it; on a uniform road it is charged < 0.03 s.

    ## Starting State

    X = 0 at speed V0, wheels rolling freely, motor torque 0. Per episode (all from the env's
    own generator): Xf, V0, Vf, μ elsewhere (`mu_default`) and, unless `friction_map` is
    given, with probability `patch_probability` one patch of μ `patch_mu` starting at
    `patch_start` m and `patch_length` m long. A start above the true braking-limit curve
    (infeasible) is lowered to 90 % of V_lim(0).

    ## Episode End

    Termination when the CG crosses Xf, or when the car stops short (V < `stop_speed`).
    Truncation at `time_limit_factor` × the oracle's time + 1 s. At the end,
    `info["episode_metrics"]` holds `t_final` (s, the crossing time interpolated within the
    step, NaN if not reached), `v_final` (m/s at the line; NaN if not reached: the car stopped
    short or ran out of time), `v_final_error` (|v_final − Vf|, NaN with `v_final`),
    `success` (1 when finished with `v_final_error` ≤ `success_tolerance` = 0.3 m/s),
    `t_switch` (s, the time of the peak speed, where traction gave way to braking, as in the
    oracle; NaN when the speed never fell 0.1 m/s below its peak),
    `distance_short` (m left), `oracle_t_final` and `oracle_t_switch` (the optimal bang-bang
    maneuver on the *true* map with the ideal force limit, docs/design.md#minimum-time, 1 cm grid) and
    `limit_ratio = oracle_t_final / t_final` for a successful episode, 0 otherwise (a car that
    crosses the line far too fast has not done the maneuver: full throttle would "beat" the
    oracle).

    `info` at every step holds `dt`, the prior map `prior_map` ((K, 3) rows x_start, x_end,
    μmax; later rows override earlier ones, empty rows have x_start ≥ x_end),
    `prior_mu_default` (μmax elsewhere), `x_final` and `v_final_target`: what the driver knows.

    ## Score

    `SCORE` (`envs.task.Score`, for leaderboards): the episode's limit_ratio itself, 0 a failed
    maneuver (the car stops short, runs out of time or misses Vf by more than `success_tolerance`;
    finite, the lowest any episode can score, so failures rank last), 1 the oracle's time. The
    thesis' bang-bang method without friction estimation (`bang_bang_uniform`, a uniform μmax =
    0.5 guess) brakes too late wherever μmax lies below 0.5 and scores 0 on nearly every episode;
    taken as the 0 of each episode, the rare episode it finishes (ratio ≈ 0.98) left only the
    0.02 floor as the span, and an agent failing there scored −49 (measured on the leaderboard's
    `default` set). The score can exceed 1 slightly (the oracle's ideal force limit has no driving
    resistance to help it brake). Score `scenario="test"` (held out) for generalisation,
    `default` with seeds from 1000 for the in-distribution test set.

    ## Arguments

    | Keyword | Default | Meaning | Allowed |
    |---|---|---|---|
    | `scenario` | `"default"` | `"default"` (random), `"tab7"` (12 m, μ 0.27, 3 → 3 m/s), `"tab6"` (30 m, μ 0.2 on 20–25 m, 0.5 elsewhere, 3 → 3 m/s), `"tab4"` (the estimation road: 30 m, μ 0.2 on 15–25 m, 0.5 elsewhere), `"test"` (the held-out test set: 40–80 m, a patch of μ 0.08–0.15, 5–20 m long from 10–60 m, in 90 % of the episodes) | the listed values |
    | `vehicle`, `vehicle_params`, `drive` | FPEV2-Kanon, 4WD | preset, field overrides, `"4wd"`/`"fwd"`/`"rwd"` | presets; fields and ranges: README, car parameters; layouts |
    | `x_final` | (15, 40) | finish line Xf in m, number or (lo, hi) | [1, 200], or a (lo, hi) pair within |
    | `v_initial`, `v_final` | (1, 5), (1, 4) | start speed V0 and target Vf in m/s | [0.5, 30], or a (lo, hi) pair within |
    | `mu_default` | (0.3, 0.5) | μmax where no patch lies | [0.05, 1.5], or a (lo, hi) pair within |
    | `friction_map` | `None` | fixed patches `[(x_start, x_end, mu_max), …]` (replaces the random patch) | non-empty, non-overlapping, −1000 ≤ x ≤ 1000 m, μmax in [0.01, 2] |
    | `patch_probability`, `patch_mu`, `patch_start`, `patch_length` | 0.7, (0.15, 0.3), (5, 30), (3, 10) | the random patch | [0, 1]; [0.05, 1.5], or a (lo, hi) pair within; [-200, 200], or a (lo, hi) pair within; [0, 200], or a (lo, hi) pair within |
    | `lambda_p0` | car's (0.16) | peak slip of the tire curves | `None` or [0.02, 0.5] |
    | `prior_map` | `"estimated"` | `"estimated"` (estimation run, docs/design.md#friction-estimation), `"true"`, `"uniform"` (μ = `prior_mu` everywhere; also the fallback of an estimation run that trusted no sweep, e.g. under speed noise far beyond its 1 m/s floor) or an explicit map `[(x_start, x_end, mu_max), …]` over `prior_mu` (e.g. the rows of `info["prior_map"]` or of `envs.core.control.friction_estimation.estimate_friction_map`) | as `friction_map` for a map |
    | `prior_mu` | 0.5 | μmax of the uniform or explicit prior elsewhere | [0.05, 1.5] |
    | `policy_frequency`, `simulation_frequency` | 500, 500 | control and physics rates in Hz (an agent is scored at the control rate it was trained at: it sets how long an action is held) | integer [10, 10000]; integer [100, 50000] |
    | `time_limit_factor` | 2.0 | truncation after this multiple of the oracle time (+1 s) | [1, 100] |
    | `stop_speed` | 0.05 | m/s below which the car has stopped short | [0, 5] |
    | `speed_weight`, `distance_weight` | 1.0, 1.0 | terminal penalty in s per m/s and s per m | [0, 1000] |
    | `success_tolerance` | 0.3 | m/s | [0, 10] |
    | `speed_noise_std`, `accel_noise_std` | 0, 0 | sensor noise (also in the estimation run) | [0, 10] |
    | `reward_shaping` | `"none"` | `"none"` (the reward of −dt and the terminal penalty only) or `"oracle"` (adds the potential-based shaping `info["reward_shaping"]` from the oracle's time and the true braking-limit curve; see Rewards) | the listed values |
    | `shaping_time_weight`, `shaping_brake_weight` | 1.0, 1.0 | weights w_t of Φ's time part (1: the oracle's pace earns 0) and w_b of its braking part (1: the share of the terminal speed penalty already certain), in `"oracle"` shaping | [0, 1000]; [0, 1000] |
    | `braking_limit_feature` | `False` | add the prior map's braking-limit speed at the CG to the observation (`prior_braking_limit`, see Observation Space) | `False`, `True` |
    | `action_mode` | `"torque"` | what an action commands: `"torque"` (motor torque / T_max per driven axle) or `"slip_target"` (slip ratio λ* = a·`slip_target_max` per driven axle, negative brakes, tracked by the env's inner SRC loop on the measured speeds; see Action Space) | the listed values |
    | `slip_target_max` | 0.4 | λ* at a = ±1 in `slip_target` mode (covers the library's peak slips 0.015–0.40 and braking) | (0, 0.9) |
    | `slip_control_natural_frequency` | 15.0 | ω_n of the inner SRC loop's double pole in rad/s (`slip_target` mode; the `src` baseline's) | [1, 100] |
    | `slip_control_frequency` | `None` | rate of the inner SRC loop in Hz (`slip_target` mode): `None` runs it once per action, a faster rate that often inside each control period, on the speed sensors read at each tick (decide at 100 Hz over a 500 Hz loop) | `None`, or an integer multiple of `policy_frequency` dividing `simulation_frequency` |

    Invalid or unknown keywords raise `ValueError` naming the key and the allowed values. So do
    combinations the physics cannot run: a car whose motors cannot beat its driving resistance at
    any speed up to the largest `v_initial`, `v_final` or the estimation run's 3 m/s, or whose
    `drag_a` is a rolling-resistance coefficient above 0.05 of its mass; and buffers the
    keywords would size above 1 GiB per sub-env.

    Episodes are generated ahead, 2 to 16 per row and about 2,048 per batch (one batched
    estimation run and oracle for all of them); a fixed noise-free road (`tab6`, `tab7`) is
    estimated once per process. This only batches work: row i's episodes come from its own
    stream in order, and each one's map and oracle depend on its own road only.

    ## Vectorized environment

    `gym.make_vec("chassis/MinimumTime-v0", num_envs=N, vectorization_mode="vector_entry_point")`
    returns `MinimumTimeVectorEnv` with same-step autoreset; sub-env i reset with seed s
    behaves exactly like this env reset with seed s + i.

    ## Version History

    * v0: initial version.
    """

    make_task = staticmethod(make_task)
    car = public_data("car", CAR_DOC)


class MinimumTimeVectorEnv(TaskVectorEnv):
    """Native batched MinimumTime-v0 (see `MinimumTimeEnv`). Same-step autoreset."""

    make_task = staticmethod(make_task)
    car = public_data("car", CAR_DOC)
