"""chassis/TireWorkload-v0: one wheel's slip ratio and slip angle for a wanted force direction."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from envs.batched import TaskEnv, TaskVectorEnv
from envs.car import ACTION_VALIDATORS as CAR_ACTION_VALIDATORS
from envs.config import check_memory, check_rates, choice, number, number_or_range, resolve_config
from envs.core import rng
from envs.core.batch import BatchState, batch_field
from envs.core.control.slip_control import (
    RIG_SRC_NATURAL_FREQUENCY,
    RIG_STEER_GAIN,
    SRC_SAMPLED_LIMIT,
    pole_placement_gains,
    rig_loops_stable,
    tire_rig_command,
)
from envs.core.plants.tire_rig import RigParams, RigRecord, RigState, rig_step, steering_path
from envs.core.tires.combined_slip import (
    TIRE_MODELS,
    TireParams,
    best_slip_for_angle,
    best_slip_pair,
    directed_workload,
    direction_constrained_workload,
    workload,
)
from envs.core.tires.curves import slip_ratio
from envs.task import Block, ObservationLayout, Score, StagedTask, public_data

#: Observation scales: speeds [m/s] and normal load [N].
SPEED_SCALE = 20.0
LOAD_SCALE = 5000.0
#: Bound of the observed speeds (ground and wheel) over SPEED_SCALE: 100 m/s.
SPEED_BOUND = 5.0
#: Bound of the observed force over the normal load (above the largest μmax, 2).
FORCE_BOUND = 2.5
#: Uniform draws per reset and environment (always the same count, so streams stay aligned).
RESET_DRAWS = 9
#: Slip angles at which the slip_angle task's oracle is solved per episode (then interpolated).
ORACLE_NODES = 33
#: Penalty weight on a longitudinal force pointing the wrong way in the slip_angle task.
WRONG_WAY_WEIGHT = 2.0
METRICS = (
    "workload",
    "directed_workload",
    "direction_error_deg",
    "peak_abs_slip",
    "mean_fx",
    "mean_fy",
    "oracle_workload",
    "oracle_directed_workload",
    "limit_ratio",
)

#: The observation (never μmax, λp0 or φ). α_max = `slip_angle_max` and α̇_max = `steer_rate_max` scale the
#: slip angle and its rate. An agent is scored on an env built with the values it was trained with.
OBSERVATION = ObservationLayout(
    (
        Block("speed", "ground speed V (measured)", "m/s", SPEED_SCALE, SPEED_BOUND),
        Block("wheel_speed", "wheel rim speed V_w = rω (measured)", "m/s", SPEED_SCALE, SPEED_BOUND),
        Block("slip", "slip ratio λ from the measured speeds", "–", 1.0, 1.0),
        Block("slip_angle", "slip angle α (measured)", "rad", "α_max", 1.0),
        Block("slip_angle_rate", "slip-angle rate (last step's, or the corner's)", "rad/s", "α̇_max", 5.0),
        Block("normal_load", "normal load N", "N", LOAD_SCALE, 5.0),
        Block(
            "force_direction", "`direction`: cos θ, sin θ; `slip_angle`: ±1 (traction / braking), 0", "–", 1.0, 1.0, 2
        ),
        Block("previous_action", "previous (clipped) action; the second entry is 0 in `slip_angle`", "–", 1.0, 1.0, 2),
        Block(
            "tire_force",
            "tire force F_x, F_y in the wheel frame over N (the rig's hub load cell; `force_feature=True`)",
            "–",
            1.0,
            FORCE_BOUND,
            "F",
        ),
    ),
    sizes={"α_max": ("slip_angle_max",), "α̇_max": ("steer_rate_max",), "F": ("force_feature",)},
)
#: What an action a ∈ [−1, 1] commands (keyword `action_mode`, like highway-env's action types): `"torque"` the wheel
#: torque / torque_max and the steering rate / steer_rate_max; `"slip_target"` the slip ratio λ* = a₀·slip_target_max
#: and the slip angle α* = a₁·slip_angle_max, tracked by the env's inner loops (the baselines' SRC and steering loop).
ACTION_MODES = ("torque", "slip_target")
#: The keywords that set the action's width (`task`: 2 in `direction`, torque and steering; 1 in `slip_angle`, torque)
#: or meaning (the action mode's), but no observation block's (the previous action stays 2 wide).
ACTION_KEYWORDS = ("task", "action_mode", "slip_target_max", "slip_control_natural_frequency")


def default_config() -> dict[str, Any]:
    """Every keyword of TireWorkload-v0 with its default (the `default` scenario)."""
    rig = RigParams()
    return {
        "scenario": "default",
        "task": "direction",
        "tire_model": "magic_formula",
        "theta_deg": (0.0, 180.0),
        "direction": "random",
        "slip_angle_peak": (0.03, 0.15),
        "speed": (5.0, 20.0),
        "normal_load": (1500.0, 3500.0),
        "mu_max": (0.3, 1.0),
        "lambda_p0": 0.16,
        "phi": 0.8,
        "wheel_radius": rig.radius,
        "wheel_inertia": rig.inertia,
        "torque_max": rig.torque_max,
        "motor_time_constant": rig.time_constant,
        "steer_rate_max": rig.steer_rate_max,
        "slip_angle_max": rig.slip_angle_max,
        "duration": 1.0,
        "settle_time": 0.3,
        "policy_frequency": 500,
        "simulation_frequency": 500,
        "speed_noise_std": 0.0,
        "slip_angle_noise_std": 0.0,
        "force_feature": False,
        "action_mode": "torque",
        "slip_target_max": 0.4,
        "slip_control_natural_frequency": RIG_SRC_NATURAL_FREQUENCY,
    }


#: Fuse-thesis Tab. 9: the λ-Method simulations' wheel (V 10 m/s, N 2500 N, μmax 1.0, λp0 0.16).
TAB9 = {"speed": 10.0, "normal_load": 2500.0, "mu_max": 1.0, "lambda_p0": 0.16, "phi": 0.8}
SCENARIOS: dict[str, dict[str, Any]] = {
    "default": {},
    "tab9": dict(TAB9),
    # The cornering experiments (Fig. 41–43): α follows a corner's profile, torque only.
    "cornering": {**TAB9, "task": "slip_angle"},
    # Held-out test distribution (train on `default`): the operating point is moved out of
    # every training range. Faster (20–30 m/s against 5–20: a slip error decays more slowly,
    # λ̇ ∝ 1/V), heavier loads (3.5–5.5 kN against 1.5–3.5) on low μmax (0.1–0.3 against
    # 0.3–1: snow to wet), so the torque that holds a slip (μmax N r, 0.35–1.65 kN of force)
    # differs from the training draws. A controller that tracks a slip target scores the same
    # at any such scale (the metrics are forces over μmax N), so the tire's shape moves too:
    # peak slip λp0 0.10–0.22 (the baselines assume the nominal 0.16, the range's middle) and
    # φ = C_y/C_x 0.6–1.0 (default 0.8) move the optimal (λ, α). Rig, task and actuator as in `default`
    # (they scale the spaces); μmax N r stays within torque_max.
    "test": {
        "speed": (20.0, 30.0),
        "normal_load": (3500.0, 5500.0),
        "mu_max": (0.1, 0.3),
        "lambda_p0": (0.1, 0.22),
        "phi": (0.6, 1.0),
    },
}

#: The leaderboard's per-episode score (envs.task.Score): 0 = `fixed_slip` on the same episode, 1 = the tire's
#: numerically optimal (λ, α).
SCORE = Score(
    "directed_workload",
    "fixed_slip",
    "oracle_directed_workload",
    floor=0.01,
    why="fixed_slip is the conventional method (SRC at ±λp0 whatever the slip angle) and the oracle the tire's "
    "optimal (λ, α), so a score is the share of the directed force fixed slip leaves that an agent recovers; "
    "the 0.01 floor covers nearly longitudinal directions, where fixed slip already is optimal.",
)

#: Physical ranges of the keywords: a road car's, formula-student car's or light truck's
#: wheel (as VehicleParams' VEHICLE_BOUNDS) from walking pace to 216 km/h, on ice to racing
#: slicks, with an in-wheel drive that can saturate the tyre and an EPS-like steering actuator.
VALIDATORS = {
    "scenario": choice(tuple(SCENARIOS)),
    "task": choice(("direction", "slip_angle")),
    "tire_model": choice(TIRE_MODELS),
    "theta_deg": number_or_range(0.0, 180.0),
    "direction": choice(("traction", "braking", "random")),
    "slip_angle_peak": number_or_range(0.0, 0.6),
    "speed": number_or_range(0.5, 60.0),
    "normal_load": number_or_range(100.0, 20000.0),
    "mu_max": number_or_range(0.05, 2.0),
    "lambda_p0": number_or_range(0.02, 0.5),
    "phi": number_or_range(0.2, 2.0),
    "wheel_radius": number(0.15, 0.6),
    "wheel_inertia": number(0.1, 20.0),
    "torque_max": number(10.0, 3e4),  # up to μmax N r = 2 · 20 kN · 0.6 m with margin
    "motor_time_constant": number(1e-4, 0.5),
    "steer_rate_max": number(0.05, 10.0),
    "slip_angle_max": number(0.02, 0.6),  # ±34°: far beyond any tyre's lateral peak
    "duration": number(0.01, 60.0),
    "settle_time": number(0.0, 60.0),
    "policy_frequency": number(10, 10000, integer=True),
    "simulation_frequency": number(100, 100000, integer=True),
    "speed_noise_std": number(0.0, 2.0),
    "slip_angle_noise_std": number(0.0, 0.1),
    "force_feature": choice((False, True)),
    "action_mode": choice(ACTION_MODES),
    "slip_target_max": CAR_ACTION_VALIDATORS["slip_target_max"],
    "slip_control_natural_frequency": CAR_ACTION_VALIDATORS["slip_control_natural_frequency"],
}
#: Episode metrics that are NaN by documentation: the direction error in the slip_angle task.
MAY_BE_NAN = ("direction_error_deg",)
#: Memory of a sub-env per physics substep of a control step [bytes]: the steering path, the
#: substep times and the corner profile's arrays (≈ 8 float64).
SUBSTEP_BYTES = 8 * 8
#: Control steps per chunk of the slip_angle oracle's mean over the steady steps.
ORACLE_CHUNK = 4096


def make_config(kwargs: dict[str, Any]) -> dict[str, Any]:
    """Validated configuration of TireWorkload-v0 (defaults ← scenario ← kwargs)."""
    name = "TireWorkload-v0"
    config = resolve_config(name, default_config(), VALIDATORS, SCENARIOS, kwargs)
    check_rates(name, config)
    steps = round(config["duration"] * config["policy_frequency"])
    if steps < 1:
        raise ValueError(
            f"{name}: duration={config['duration']} is invalid: it must last at least one control period "
            f"(policy_frequency={config['policy_frequency']})"
        )
    if round(config["settle_time"] * config["policy_frequency"]) >= steps:
        raise ValueError(
            f"{name}: settle_time={config['settle_time']} is invalid: it must be shorter than "
            f"duration={config['duration']} by one control period (policy_frequency={config['policy_frequency']})"
        )
    if config["task"] == "slip_angle" and config["slip_angle_peak"][1] > config["slip_angle_max"]:
        raise ValueError(
            f"{name}: slip_angle_peak={config['slip_angle_peak']} is invalid: it must not exceed "
            f"slip_angle_max={config['slip_angle_max']}"
        )
    if config["action_mode"] == "slip_target":
        check_slip_target_loops(name, config)
    # The oracle assumes the drive can hold the tire at its limit: T_max ≥ μmax N r.
    needed = config["mu_max"][1] * config["normal_load"][1] * config["wheel_radius"]
    if config["torque_max"] < needed:
        raise ValueError(
            f"{name}: torque_max={config['torque_max']} is invalid: the tire's largest force needs "
            f"mu_max·normal_load·wheel_radius = {needed:.0f} N m"
        )
    return config


def check_slip_target_loops(name: str, config: dict[str, Any]) -> None:
    """The slip-target mode's loops must hold at the control rate, and the wheel speed they aim at must stay within
    the observation's bound (a clipped reading would leave the SRC blind)."""
    frequency = config["slip_control_natural_frequency"]
    steer_gain = RIG_STEER_GAIN if config["task"] == "direction" else 0.0  # `slip_angle`: α is the corner's
    if not rig_loops_stable(frequency, steer_gain, 1.0 / config["policy_frequency"]):
        needed = max(frequency / SRC_SAMPLED_LIMIT, steer_gain)
        raise ValueError(
            f"{name}: policy_frequency={config['policy_frequency']} is invalid with action_mode='slip_target': the "
            f"inner loops need at least {needed:g} Hz (slip_control_natural_frequency={frequency:g} / "
            f"{SRC_SAMPLED_LIMIT:g}" + (f", the steering loop's {steer_gain:g})" if steer_gain else ")")
        )
    fastest, bound = config["speed"][1] / (1.0 - config["slip_target_max"]), SPEED_BOUND * SPEED_SCALE
    if fastest > bound:
        raise ValueError(
            f"{name}: slip_target_max={config['slip_target_max']} is invalid with speed={config['speed']}: its wheel "
            f"speed target V/(1 − λ*) reaches {fastest:.1f} m/s, beyond the observed {bound:g} m/s"
        )


def rig_from_config(config: dict[str, Any]) -> RigParams:
    return RigParams(
        radius=config["wheel_radius"],
        inertia=config["wheel_inertia"],
        torque_max=config["torque_max"],
        time_constant=config["motor_time_constant"],
        steer_rate_max=config["steer_rate_max"],
        slip_angle_max=config["slip_angle_max"],
    )


@dataclass
class Conditions(BatchState):
    """What each episode draws: the rig's operating point and the task's target."""

    speed: np.ndarray = batch_field()  # ground speed V [m/s]
    normal_load: np.ndarray = batch_field()  # N [N]
    theta: np.ndarray = batch_field()  # wanted force direction θ [rad] (`direction`)
    forward: np.ndarray = batch_field(fill=True, dtype=bool)  # traction (else braking) corner (`slip_angle`)
    alpha_peak: np.ndarray = batch_field()  # the corner's signed peak slip angle [rad] (`slip_angle`)


@dataclass
class Episode(BatchState):
    """Per-episode state besides the rig's, zero at reset: the slip-angle rate, the previous action, the
    slip-target mode's loop integral, the last step's forces (f = F/N) and the steady part's metric sums and peak."""

    slip_angle_rate: np.ndarray = batch_field()
    previous_action: np.ndarray = batch_field((2,))
    slip_integral: np.ndarray = batch_field()  # the slip-target mode's SRC integral [N m]
    fx: np.ndarray = batch_field()
    fy: np.ndarray = batch_field()
    sum_workload: np.ndarray = batch_field()
    sum_directed_workload: np.ndarray = batch_field()
    sum_direction_error: np.ndarray = batch_field()
    sum_fx: np.ndarray = batch_field()  # of f_x / μmax
    sum_fy: np.ndarray = batch_field()  # of f_y / μmax
    peak_abs_slip: np.ndarray = batch_field()


@dataclass
class Oracle(BatchState):
    """The physical limit of each episode, solved at reset: its directed workload; `direction`:
    the optimal (λ, α); `slip_angle`: the best λ and workload at ORACLE_NODES slip angles 0 … |α_peak|."""

    directed_workload: np.ndarray = batch_field()
    slip: np.ndarray = batch_field()
    slip_angle: np.ndarray = batch_field()
    node_slip: np.ndarray = batch_field((ORACLE_NODES,))
    node_workload: np.ndarray = batch_field((ORACLE_NODES,))


class TireWorkloadTask(StagedTask):
    """Batched task logic of TireWorkload-v0; the single env is a batch of one."""

    def __init__(self, num_envs: int, config: dict[str, Any]):
        self.num_envs = num_envs
        self.config = config
        self.rig = rig_from_config(config)
        self.model = config["tire_model"]
        self.steered = config["task"] == "direction"
        self.n_actions = 2 if self.steered else 1
        self.action_mode = config["action_mode"]
        self.slip_target_max = config["slip_target_max"]
        # The baselines' SRC gains: a double pole on the wheel's own inertia, ζ = 1.
        self.slip_gains = pole_placement_gains(
            np.float64(self.rig.inertia), self.rig.radius, config["slip_control_natural_frequency"], 1.0
        )
        self.dt = 1.0 / config["policy_frequency"]
        self.n_substeps = config["simulation_frequency"] // config["policy_frequency"]
        keys = ("simulation_frequency", "policy_frequency")
        check_memory("TireWorkload-v0", keys, self.n_substeps * SUBSTEP_BYTES, num_envs)
        self.max_steps = int(round(config["duration"] * config["policy_frequency"]))
        self.settle_steps = int(round(config["settle_time"] * config["policy_frequency"]))
        self.noise = (config["speed_noise_std"], config["slip_angle_noise_std"])
        self.dt_column = np.full(num_envs, self.dt)

        self.state = RigState.zeros(num_envs)
        self.streams = rng.seed_states(np.arange(num_envs))
        self.steps = np.zeros(num_envs, dtype=np.int64)
        self.conditions = Conditions.zeros(num_envs)
        self.tire = TireParams(np.zeros(num_envs), np.zeros(num_envs), np.zeros(num_envs))
        self.episode = Episode.zeros(num_envs)
        self.oracle = Oracle.zeros(num_envs)
        scales = {"α_max": self.rig.slip_angle_max, "α̇_max": self.rig.steer_rate_max, "F": 2 * config["force_feature"]}
        self.observation_layout = OBSERVATION.resolve(**scales)
        self.obs = self.observation_layout.zeros(num_envs)
        self.single_action_space = spaces.Box(-1.0, 1.0, (self.n_actions,), np.float32)
        self.single_observation_space = self.observation_layout.space()
        self.primary_metric = SCORE.primary

    # ---------------------------------------------------------------- reset
    def reset(self, index: np.ndarray) -> None:
        """Draw new episodes for rows `index` from their own streams; solve their oracles."""
        cfg = self.config
        self.streams[index], u = rng.uniform(self.streams[index], RESET_DRAWS)
        drawn = self.conditions
        drawn.theta[index] = np.deg2rad(rng.draw(cfg["theta_deg"], u[:, 0]))
        drawn.forward[index] = (u[:, 1] < 0.5) if cfg["direction"] == "random" else cfg["direction"] == "traction"
        drawn.alpha_peak[index] = rng.draw(cfg["slip_angle_peak"], u[:, 2]) * np.where(u[:, 3] < 0.5, 1.0, -1.0)
        drawn.speed[index] = rng.draw(cfg["speed"], u[:, 4])
        drawn.normal_load[index] = rng.draw(cfg["normal_load"], u[:, 5])
        self.tire.mu_max[index] = rng.draw(cfg["mu_max"], u[:, 6])
        self.tire.lambda_p0[index] = rng.draw(cfg["lambda_p0"], u[:, 7])
        self.tire.phi[index] = rng.draw(cfg["phi"], u[:, 8])

        self.state.clear(index)  # zero torque, α = 0 and
        self.state.wheel_speed[index] = drawn.speed[index]  # rolling freely: λ = 0
        self.episode.clear(index)  # both the steering and the corner start at rest
        self.steps[index] = 0
        self._solve_oracle(index)
        self.observe(index, None)

    def _profile(self, index: Any, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The slip_angle task's corner α = α_peak sin²(πt/T) and its rate at times t (n, K)."""
        period = self.max_steps * self.dt
        peak = self.conditions.alpha_peak[index][:, None]
        phase = np.pi * t / period
        return peak * np.sin(phase) ** 2, peak * np.pi / period * np.sin(2.0 * phase)

    def _solve_oracle(self, index: np.ndarray) -> None:
        """Physical limit of the new episodes: the tire model's best directed workload.

        direction: the numerically optimal (λ, α) for θ (`best_slip_pair`); slip_angle: the
        best workload at each slip angle of the corner, solved at ORACLE_NODES angles from 0
        to |α_peak| and interpolated at the steady steps' angles (the episode mean is within
        1e-4 of a solve at every step, tested).
        """
        tire = self.tire.take(index)
        drawn, oracle = self.conditions.take(index), self.oracle
        if self.steered:
            slip, alpha, value = best_slip_pair(self.model, drawn.theta, tire, self.rig.slip_angle_max)
            oracle.slip[index], oracle.slip_angle[index], oracle.directed_workload[index] = slip, alpha, value
            return
        nodes = np.abs(drawn.alpha_peak)[:, None] * np.linspace(0.0, 1.0, ORACLE_NODES)
        slip, eta = best_slip_for_angle(self.model, nodes, tire, drawn.forward)
        oracle.node_slip[index], oracle.node_workload[index] = slip, eta
        # The mean over the steady steps in chunks: its memory stays fixed for long episodes.
        total = np.zeros(len(index))
        for first in range(self.settle_steps, self.max_steps, ORACLE_CHUNK):
            ends = (np.arange(first, min(first + ORACLE_CHUNK, self.max_steps)) + 1) * self.dt
            alpha, _ = self._profile(index, np.broadcast_to(ends, (len(index), ends.size)))
            total += self._interpolate(eta, alpha, index).sum(axis=1)
        oracle.directed_workload[index] = total / (self.max_steps - self.settle_steps)

    def _interpolate(self, table: np.ndarray, alpha: np.ndarray, index: Any) -> np.ndarray:
        """Row-wise linear interpolation at |α| (n, K) of a table on the nodes 0 … |α_peak|."""
        peak = np.maximum(np.abs(self.conditions.alpha_peak[index]), 1e-12)[:, None]
        position = np.clip(np.abs(alpha) / peak * (ORACLE_NODES - 1), 0.0, ORACLE_NODES - 1)
        low = np.minimum(position.astype(np.int64), ORACLE_NODES - 2)
        frac = position - low
        return np.take_along_axis(table, low, axis=1) * (1.0 - frac) + np.take_along_axis(table, low + 1, axis=1) * frac

    # ---------------------------------------------------------------- step stages
    def advance(self, action: np.ndarray) -> RigRecord:
        """One control period of the rig; records the slip-angle rate, the action and the forces."""
        rig = self.rig
        sub_dt = self.dt / self.n_substeps
        command = self.actuator_command(action)
        alpha_before = self.state.slip_angle.copy()
        if self.steered:
            path = steering_path(alpha_before, command[:, 1], rig, sub_dt, self.n_substeps)
        else:
            t = self.steps[:, None] * self.dt + np.arange(1, self.n_substeps + 1) * sub_dt
            path, _ = self._profile(slice(None), t)
        drawn, episode = self.conditions, self.episode
        torque = command[:, 0] * rig.torque_max
        record = rig_step(self.model, rig, self.state, self.tire, drawn.speed, drawn.normal_load, torque, path, sub_dt)
        if self.steered:
            episode.slip_angle_rate[:] = (self.state.slip_angle - alpha_before) / self.dt
        else:  # the corner's rate at the step's end (the base counts the step after advance)
            episode.slip_angle_rate[:] = self._profile(slice(None), (self.steps[:, None] + 1) * self.dt)[1][:, 0]
        episode.previous_action[:, : action.shape[1]] = action
        episode.fx[:], episode.fy[:] = record.fx, record.fy
        return record

    def actuator_command(self, action: np.ndarray) -> np.ndarray:
        """The clipped action as (torque / torque_max, steering rate / steer_rate_max) columns. Torque mode: the
        action itself. Slip-target mode: one step of the baselines' loops (`tire_rig_command`) towards λ* = a₀ ·
        slip_target_max and α* = a₁ · slip_angle_max on the current observation's measured speeds and slip angle
        (noise and float32 rounding included: what a controller reads)."""
        if self.action_mode == "torque":
            return action
        rig = self.rig
        command, self.episode.slip_integral[:] = tire_rig_command(
            self.observation_layout.decode(self.obs),
            action[:, 0] * self.slip_target_max,
            action[:, 1] * rig.slip_angle_max if self.steered else None,
            self.episode.slip_integral,
            self.slip_gains,
            RIG_STEER_GAIN,
            self.dt,
            rig.torque_max,
            rig.steer_rate_max,
        )
        return command

    def reward_terms(self, action: np.ndarray, record: RigRecord) -> dict[str, np.ndarray]:
        """direction: (f·e_θ/μmax, 0); slip_angle: (η, −2·max(0, wrong-way f_x)/μmax)."""
        mu, fx, fy = self.tire.mu_max, record.fx, record.fy
        if self.steered:
            force, wrong_way = directed_workload(fx, fy, self.conditions.theta, mu), np.zeros_like(fx)
        else:
            sign = np.where(self.conditions.forward, 1.0, -1.0)
            force, wrong_way = workload(fx, fy, mu), -WRONG_WAY_WEIGHT * np.maximum(-sign * fx, 0.0) / mu
        return {"reward_force": force, "reward_wrong_direction": wrong_way}

    def accumulate(self, record: RigRecord) -> None:
        """Steady-part sums of the episode metrics (steps after settle_time)."""
        steady = self.steps > self.settle_steps
        mu = self.tire.mu_max
        fx, fy = record.fx, record.fy
        eta = workload(fx, fy, mu)
        if self.steered:
            theta = self.conditions.theta
            directed = directed_workload(fx, fy, theta, mu)
            error = np.abs(np.angle(np.exp(1j * (np.arctan2(fy, fx) - theta))))
        else:
            directed = direction_constrained_workload(fx, fy, mu, self.conditions.forward)
            error = np.zeros_like(fx)
        episode = self.episode
        for total, value in (
            (episode.sum_workload, eta),
            (episode.sum_directed_workload, directed),
            (episode.sum_direction_error, error),
            (episode.sum_fx, fx / mu),
            (episode.sum_fy, fy / mu),
        ):
            total += np.where(steady, value, 0.0)
        episode.peak_abs_slip[:] = np.where(
            steady, np.maximum(episode.peak_abs_slip, np.abs(record.slip)), episode.peak_abs_slip
        )

    def step_info(self) -> dict[str, np.ndarray]:
        """Per-step info: dt and, privileged, the tire model's optimal slip ratio and slip angle
        now (`oracle_slip_target`, `oracle_slip_angle_target`)."""
        if self.steered:
            slip, alpha = self.oracle.slip, self.oracle.slip_angle
        else:
            alpha = self.state.slip_angle
            slip = self._interpolate(self.oracle.node_slip, alpha[:, None], slice(None))[:, 0]
        return {
            "dt": self.dt_column.copy(),
            "oracle_slip_target": slip.copy(),
            "oracle_slip_angle_target": alpha.copy(),
        }

    def observe(self, index: Any, record: RigRecord | None) -> None:
        """Sensors → scaled observation rows (noise-free at reset, record None)."""
        drawn = self.conditions
        speed = drawn.speed[index]
        wheel = self.state.wheel_speed[index]
        alpha = self.state.slip_angle[index]
        if record is not None and (self.noise[0] > 0 or self.noise[1] > 0):
            self.streams[index], z = rng.normal(self.streams[index], 3)
            speed, wheel, alpha = (
                speed + self.noise[0] * z[:, 0],
                wheel + self.noise[0] * z[:, 1],
                alpha + self.noise[1] * z[:, 2],
            )
        if self.steered:
            theta = drawn.theta[index]
            direction = np.stack([np.cos(theta), np.sin(theta)], axis=1)
        else:
            direction = np.stack([np.where(drawn.forward[index], 1.0, -1.0), np.zeros(len(speed))], axis=1)
        values = {
            "speed": speed,
            "wheel_speed": wheel,
            "slip": slip_ratio(wheel, speed),
            "slip_angle": alpha,
            "slip_angle_rate": self.episode.slip_angle_rate[index],
            "normal_load": drawn.normal_load[index],
            "force_direction": direction,
            "previous_action": self.episode.previous_action[index],
        }
        if self.config["force_feature"]:  # the last step's force, zero at reset (rolling freely at α = 0)
            values["tire_force"] = np.stack([self.episode.fx[index], self.episode.fy[index]], axis=1)
        self.observation_layout.write(self.obs, index, **values)

    # ---------------------------------------------------------------- metrics
    def episode_metrics(self, index: np.ndarray) -> dict[str, np.ndarray]:
        """Reward-independent metrics over the steady part for rows `index` (episode end)."""
        count = np.maximum(self.steps[index] - self.settle_steps, 1)
        episode = self.episode.take(index)
        directed = episode.sum_directed_workload / count
        oracle = self.oracle.directed_workload[index]
        return {
            "workload": episode.sum_workload / count,
            "directed_workload": directed,
            "direction_error_deg": (
                np.rad2deg(episode.sum_direction_error / count) if self.steered else np.full(len(index), np.nan)
            ),
            "peak_abs_slip": episode.peak_abs_slip,
            "mean_fx": episode.sum_fx / count,
            "mean_fy": episode.sum_fy / count,
            "oracle_workload": np.ones(len(index)),
            "oracle_directed_workload": oracle,
            "limit_ratio": directed / np.maximum(oracle, 1e-9),
        }

    def trace_signals(self) -> dict[str, np.ndarray]:
        """True physical signals for plots: not seen by controllers."""
        fx, fy = self.episode.fx, self.episode.fy
        return {
            "time": self.steps * self.dt,
            "slip": slip_ratio(self.state.wheel_speed, self.conditions.speed),
            "slip_angle": self.state.slip_angle.copy(),
            "motor_torque": self.state.motor_torque.copy(),
            "workload": workload(fx, fy, self.tire.mu_max),
            "force_direction_deg": np.rad2deg(np.arctan2(fy, fx)),
        }

    def render_frame(self, i: int) -> np.ndarray:
        from envs.render.tire_workload import render_frame

        return render_frame(self, i)


#: What `env.rig` is (what a controller's engineer knows).
RIG_DOC = "The tire rig (RigParams): wheel, motor, steering limits; public, not privileged."


def make_task(num_envs: int, kwargs: dict[str, Any]) -> TireWorkloadTask:
    return TireWorkloadTask(num_envs, make_config(kwargs))


class TireWorkloadEnv(TaskEnv):
    """
    ## Description

    One wheel of an in-wheel-motor car on a tire rig (Fuse-thesis chapter 5, docs/design.md#tireworkload-v0): the
    ground speed V and the normal load N are held, the agent spins the wheel with its motor
    (slip ratio λ = (V_w − V)/max(|V_w|, |V|), eq. 2-15, through the wheel's rotational
    dynamics) and, in the `direction` task, steers it (slip angle α). A tire's force is
    bounded by μmax·N; using all of it in a wanted direction θ needs the right *pair* (λ, α).
    The thesis' λ-Method gives that pair in closed form under its own tire model (eqs.
    5-1..5-9, the `lambda_method` baseline); on a brush tire or a combined-slip Magic Formula
    tire the pair misses the direction, which a learned controller can correct.

    Physics (envs.core.plants.tire_rig, envs.core.tires.combined_slip): (J/r²) dV_w/dt = T/r − N f_x(λ, α)
    with a semi-implicit wheel update, a first-order motor lag (`motor_time_constant`),
    |T| ≤ `torque_max`, a rate- and range-limited steering actuator; the tire model is
    `tire_model`:

    * `"lambda_method"`: force μ(|λ|)N along V⃗_w − V⃗ with the combined slip |λ| of eqs.
      2-16..2-18 and a Magic Formula μ(·) peaking at λp0;
    * `"brush"`: the brush model (eqs. 2-20..2-31), stiffness ratio φ, K_b = 1/λp0;
    * `"magic_formula"`: a combined-slip Magic Formula (PAC2002 weighting, CommonRoad
      coefficients), capped on the friction circle.

    Tasks (`task`):

    * `"direction"`: a force direction θ ∈ [0°, 180°] in the wheel frame per episode (0°
      traction, 90° lateral, 180° braking), observed. Action: torque and steering rate.
    * `"slip_angle"`: α follows a corner, α(t) = α_peak sin²(πt/T) (the cornering
      experiments, Fig. 41–43), observed; the force must point forward (traction) or
      backward (braking). Action: torque only.

    ## Action Space

    `Box(-1, 1, (U,), float32)`, U = 2 in `direction`, 1 in `slip_angle` (set by `task`):
    wheel torque as a fraction of `torque_max` (negative brakes), and the steering rate as a
    fraction of `steer_rate_max` (α is held within ±`slip_angle_max`). Values outside
    [−1, 1] are clipped; NaN or inf raise `ValueError`.

    With `action_mode="slip_target"` (like highway-env's action types) the entries command the
    slip ratio λ* = a₀·`slip_target_max` and the slip angle α* = a₁·`slip_angle_max` instead (in
    `slip_angle`, a₀ alone: α is the corner's), and the env's inner loops track them at the control
    rate: the baselines' SRC (`src_torque`, a double pole at `slip_control_natural_frequency` on the
    wheel's inertia) and steering loop (rate = 30 (α* − α) within ±`steer_rate_max`,
    `slip_angle_rate_command`), on the measured signals as the observation shows them
    (`tire_rig_command`). Commanding the λ-Method's pair reproduces `lambda_method`. Designed in
    continuous time, the loops need `policy_frequency` ≥ `slip_control_natural_frequency` / 0.8 (the
    sampled SRC is unstable beyond ω_n·dt ≈ 0.83) and, in `direction`, ≥ 30 Hz, and a wheel speed
    V/(1 − `slip_target_max`) within the observed 100 m/s; other values are refused. The baselines act in
    torque mode and refuse this one; scoreboards run them on a torque-mode env beside such an agent.

    ## Observation Space

    `Box(-high, high, (10 + F,), float32)`, clipped to the bounds below; never μmax, λp0 or φ. The blocks
    in vector order (an entry is the physical value divided by its scaling;
    `env.observation_layout.decode(obs)` gives the values back by name), α_max = `slip_angle_max`,
    α̇_max = `steer_rate_max`, F = 2 with `force_feature=True`, else 0:

    | Observation | Name | Width | Unit | Scaling | Bound |
    |---|---|---|---|---|---|
    | ground speed V (measured) | `speed` | 1 | m/s | / 20 | ±5 |
    | wheel rim speed V_w = rω (measured) | `wheel_speed` | 1 | m/s | / 20 | ±5 |
    | slip ratio λ from the measured speeds | `slip` | 1 | – | 1 | ±1 |
    | slip angle α (measured) | `slip_angle` | 1 | rad | / α_max | ±1 |
    | slip-angle rate (last step's, or the corner's) | `slip_angle_rate` | 1 | rad/s | / α̇_max | ±5 |
    | normal load N | `normal_load` | 1 | N | / 5000 | ±5 |
    | `direction`: cos θ, sin θ; `slip_angle`: ±1 (traction / braking), 0 | `force_direction` | 2 | – | 1 | ±1 |
    | previous (clipped) action; the second entry is 0 in `slip_angle` | `previous_action` | 2 | – | 1 | ±1 |
    | tire force F_x, F_y in the wheel frame over N (the rig's hub load cell; `force_feature=True`) | `tire_force` | F | – | 1 | ±2.5 |

    `tire_force` is the last control step's force (the mean over its substeps, as the reward's), noise-free,
    zero at reset. It is what `extremum_seeking` climbs on (`info["reward_force"]` is its component along θ
    over μmax N); without it an agent sees the force only through the wheel's response to its torque.

    ## Rewards

    Per step, from the tire force at the end of each substep (averaged over the step):
    `direction`: the force component along θ divided by μmax·N (at most 1;
    `info["reward_force"]`). `slip_angle`: the workload η = |F|/(μmax N) (`reward_force`)
    minus 2 × the longitudinal force fraction pointing the wrong way
    (`info["reward_wrong_direction"]`), so braking in a traction corner costs more than the
    lateral force it earns.

    ## Starting State

    The wheel rolls freely (λ = 0) at α = 0 with zero torque; the first observation is
    noise-free. θ, the corner (α_peak with a random sign, traction or braking), V, N,
    μmax, λp0 and φ are drawn per episode from their keywords (a number fixes them).

    ## Episode End

    Truncation after `duration` seconds (500 steps by default); no termination. At the last
    step `info["episode_metrics"]` holds, over the steady part (steps ending after
    `settle_time`): `workload` (mean η), `directed_workload` (`direction`: mean force
    component along θ over μmax N; `slip_angle`: mean η counted only while the longitudinal
    force points the wanted way), `direction_error_deg` (mean |force direction − θ|; NaN in
    `slip_angle`), `peak_abs_slip` (max |λ| at the control steps' ends), `mean_fx`, `mean_fy`
    (mean forces over μmax N), `oracle_workload` = 1 (the friction circle μmax N; with a
    prescribed slip angle the achievable η can be lower) and `oracle_directed_workload` (the tire model's
    numerically optimal (λ, α) for θ, or best λ at each slip angle of the corner, with the
    least slip among equals), and `limit_ratio = directed_workload /
    oracle_directed_workload`.

    `info` at every step holds `dt` and, privileged and labelled so, `oracle_slip_target`
    and `oracle_slip_angle_target` (the optimal λ and α now; used only by the
    `optimal_pair` oracle baseline).

    ## Score

    `SCORE` (`envs.task.Score`, for leaderboards): per episode (directed_workload − m_ref) /
    max(oracle_directed_workload − m_ref, 0.01), m_ref the `fixed_slip` baseline's
    directed_workload on the same episode: 0 is the conventional fixed slip ratio, 1 the tire
    model's numerically optimal (λ, α). The floor keeps the span finite where fixed slip already
    is optimal (θ near 0° or 180°, a purely longitudinal force). Score `scenario="test"` (held
    out) for generalisation, `default` with seeds from 1000 for the in-distribution test set.

    ## Arguments

    | Keyword | Default | Meaning | Allowed |
    |---|---|---|---|
    | `scenario` | `"default"` | `"default"`, `"tab9"` (Tab. 9 wheel: V 10 m/s, N 2500 N, μmax 1, λp0 0.16, φ 0.8), `"cornering"` (Tab. 9 wheel, `slip_angle` task), `"test"` (the held-out test set: V 20–30 m/s, N 3.5–5.5 kN, μmax 0.1–0.3, λp0 0.10–0.22, φ 0.6–1.0) | the listed values |
    | `task` | `"direction"` | `"direction"` or `"slip_angle"` | the listed values |
    | `tire_model` | `"magic_formula"` | `"lambda_method"`, `"brush"`, `"magic_formula"` | the listed values |
    | `theta_deg` | (0, 180) | force direction θ in degrees, number or (lo, hi) range | [0, 180], or a pair within |
    | `direction` | `"random"` | `slip_angle` task: `"traction"`, `"braking"` or `"random"` | the listed values |
    | `slip_angle_peak` | (0.03, 0.15) | corner's peak slip angle magnitude in rad (beyond asin λp0 ≈ 0.161 the λ-Method has no braking point, see `lambda_method_slip_for_angle`) | [0, 0.6] and ≤ `slip_angle_max`, or a pair within |
    | `speed` | (5, 20) | ground speed V in m/s | [0.5, 60], or a pair within |
    | `normal_load` | (1500, 3500) | N in newtons | [100, 20000], or a pair within |
    | `mu_max` | (0.3, 1.0) | peak friction (ice to racing slicks) | [0.05, 2], or a pair within |
    | `lambda_p0` | 0.16 | peak slip ratio of the pure longitudinal curve | [0.02, 0.5], or a pair within |
    | `phi` | 0.8 | stiffness ratio φ = C_y/C_x (brush, Magic Formula) | [0.2, 2], or a pair within |
    | `wheel_radius`, `wheel_inertia` | 0.302 m, 1.24 kg m² | FPEV2-Kanon front wheel | [0.15, 0.6], [0.1, 20] |
    | `torque_max`, `motor_time_constant` | 1200 N m, 0.005 s | rig drive [assumed] | [10, 3e4] and ≥ μmax N r at the ranges' tops, [1e-4, 0.5] |
    | `steer_rate_max`, `slip_angle_max` | 1 rad/s, 0.35 rad | steering actuator [assumed] | [0.05, 10], [0.02, 0.6] |
    | `duration`, `settle_time` | 1.0 s, 0.3 s | episode length; start of the metrics' steady part | [0.01, 60] and ≥ a control period, [0, 60] and a control period before the end |
    | `policy_frequency`, `simulation_frequency` | 500, 500 | control and physics rates in Hz, a whole multiple | integer [10, 1e4], integer [100, 1e5]; in `slip_target` mode policy_frequency ≥ slip_control_natural_frequency / 0.8 and, in `direction`, ≥ 30 |
    | `speed_noise_std`, `slip_angle_noise_std` | 0, 0 | Gaussian noise on measured speeds (m/s) and α (rad) | [0, 2], [0, 0.1] |
    | `force_feature` | `False` | add the tire force (noise-free) to the observation (`tire_force`, see Observation Space) | `False`, `True` |
    | `action_mode` | `"torque"` | what an action commands: `"torque"` (torque and steering rate) or `"slip_target"` (λ* and α*, tracked by the env's inner loops; see Action Space) | the listed values |
    | `slip_target_max` | 0.4 | λ* at a₀ = ±1 in `slip_target` mode | (0, 0.9), and speed's top / (1 − slip_target_max) ≤ 100 m/s |
    | `slip_control_natural_frequency` | 60.0 | ω_n of the inner SRC loop's double pole in rad/s (`slip_target` mode; the baselines') | [1, 100] |

    Every range keyword takes a number or a (lo, hi) pair. Invalid or unknown keywords raise
    `ValueError` naming the key, the value and the allowed range; so do the cross-checks in
    the table and a batch whose substep buffers (`simulation_frequency` /
    `policy_frequency` substeps per control step) would not fit in memory.

    ## Vectorized environment

    `gym.make_vec("chassis/TireWorkload-v0", num_envs=N, vectorization_mode="vector_entry_point")`
    returns `TireWorkloadVectorEnv`: the same batched core with N rows, same-step autoreset.
    Sub-env i reset with seed s behaves exactly like this env reset with seed s + i.

    ## Version History

    * v0: initial version.
    """

    make_task = staticmethod(make_task)
    rig = public_data("rig", RIG_DOC)


class TireWorkloadVectorEnv(TaskVectorEnv):
    """Native batched TireWorkload-v0 (see `TireWorkloadEnv` for the task). Same-step autoreset."""

    make_task = staticmethod(make_task)
    rig = public_data("rig", RIG_DOC)
