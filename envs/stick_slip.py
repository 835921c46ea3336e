"""chassis/StickSlip-v0: micrometre positioning of a mass with stick-slip friction."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from envs.batched import TaskEnv, TaskVectorEnv
from envs.config import check_rates, choice, number, number_or_range, optional, resolve_config
from envs.core import rng
from envs.core.batch import BatchState, batch_field
from envs.core.plants.friction import KarnoppParams, LuGreParams, PlantState, karnopp_step, lugre_step
from envs.core.plants.positioning import DURATION, LENGTH, START, paper_moves, reference
from envs.task import Block, LogScale, ObservationLayout, Score, StagedTask

#: Error scale of the observation and the reward: errors are seen as log10(1 + |e|/1 µm) over
#: 6 decades (1 µm … 1 m ↦ 0.05 … 1).
ERROR_SCALE = LogScale(unit=1e-6, decades=6.0)
#: Velocity scale of the observation: 1 µm/s … 10 m/s on 7 decades.
VELOCITY_LOG_SCALE = LogScale(unit=1e-6, decades=7.0)
#: Reference scales of the observation: position [m], velocity [m/s], acceleration [m/s²].
POSITION_SCALE, VELOCITY_SCALE, ACCEL_SCALE = 10.0, 10.0, 20.0
#: Dwells reported one by one in the episode metrics (`dwell_k_error_um`).
REPORTED_DWELLS = 4
MAX_MOVES = 8
#: Generated references per kind: (move length [m], move duration [s], dwell [s]); step
#: lengths are drawn log-uniformly (micrometres to millimetres).
GENERATED = {
    "random": {"move_length": (0.01, 2.0), "move_duration": (0.5, 2.0), "dwell_time": (0.5, 2.0)},
    "step": {"move_length": (1e-6, 1e-3), "move_duration": (0.02, 0.2), "dwell_time": (0.3, 0.6)},
}
PARAMETER_KEYS = ("mass", "sigma0", "sigma1", "sigma2", "coulomb", "static", "stribeck_velocity")
METRICS = (
    "rms_error_um",
    "max_error_um",
    "dwell_error_um",
    "final_dwell_error_um",
    *(f"dwell_{k + 1}_error_um" for k in range(REPORTED_DWELLS)),
    "control_effort",
    "runaway",
)

#: The observation. Errors and velocities are log-scaled so that 1 µm and 1 m both give a signal. No
#: keyword changes its size or scaling (`OBSERVATION.keywords` is empty).
OBSERVATION = ObservationLayout(
    (
        Block("error", "tracking error e = x_d − x (measured position)", "m", ERROR_SCALE, 1.5),
        Block("error_rate", "error rate ė", "m/s", VELOCITY_LOG_SCALE, 1.5),
        Block("reference_position", "reference position x_d", "m", POSITION_SCALE, 5.0),
        Block("reference_velocity", "reference velocity ẋ_d", "m/s", VELOCITY_SCALE, 5.0),
        Block("reference_accel", "reference acceleration ẍ_d", "m/s²", ACCEL_SCALE, 5.0),
        Block("velocity", "velocity v", "m/s", VELOCITY_LOG_SCALE, 1.5),
        Block(
            "previous_action",
            "previous force command u / force_limit (`force` mode: the clipped action)",
            "–",
            1.0,
            1.0,
        ),
    )
)
#: Keywords that set what an action means: an agent is scored on an env built with the values it was trained with.
ACTION_KEYWORDS = ("action_mode", "force_rate_max")


def default_config() -> dict[str, Any]:
    """Every keyword of StickSlip-v0 with its default (the `default` scenario)."""
    lugre, karnopp = LuGreParams(), KarnoppParams()
    return {
        "scenario": "default",
        "reference": "random",
        "friction_model": "lugre",
        "moves": 4,
        "move_length": None,
        "move_duration": None,
        "dwell_time": None,
        "mass": 1.0,
        "sigma0": lugre.sigma0,
        "sigma1": lugre.sigma1,
        "sigma2": lugre.sigma2,
        "coulomb": lugre.coulomb,
        "static": lugre.static,
        "stribeck_velocity": lugre.stribeck_velocity,
        "stick_velocity": karnopp.stick_velocity,
        "force_limit": 100.0,
        "action_mode": "force",
        "force_rate_max": 2000.0,
        "disturbance_amplitude": 0.0,
        "disturbance_frequency": 1.0,
        "disturbance_noise": 0.0,
        "position_noise_std": 0.0,
        "effort_weight": 1e-3,
        "runaway_error": None,
        "policy_frequency": 1000,
        "simulation_frequency": 10000,
    }


SCENARIOS: dict[str, dict[str, Any]] = {
    "default": {},
    # Jeon-2000: eq. 36 with T = 16 s, controller and plant at 10 kHz (0.1 ms).
    "paper": {"reference": "paper", "policy_frequency": 10000, "simulation_frequency": 10000},
    "step": {"reference": "step"},
    # Held-out test distribution (train on `default`): the plant is no longer Table 1's, and the
    # moves are longer. Mass 0.5–2 kg (default 1 kg; the PID's gains and the adaptive law's
    # first estimate use Table 2's m̂₀ = 1.5 kg, 3× the lightest), Coulomb friction 0.5–1.5 N and static
    # friction 1.5–2.5 N (1 and 1.5 N in default: another breakaway force and stick-slip gap);
    # moves of 2–4 m (default 1 cm–2 m) over 1–3 s (default 0.5–2 s), so the peak reference
    # acceleration 2πL/T² stays ≤ 25 m/s² and a 2-kg stage needs at most half the 100 N force
    # limit. (Millimetre moves were tried: there the PID's dwell error falls to the adaptive
    # law's, ≈ 12 µm, and the set no longer tells the compensation apart.) Force limit and
    # rates as in `default`.
    "test": {
        "mass": (0.5, 2.0),
        "coulomb": (0.5, 1.5),
        "static": (1.5, 2.5),
        "move_length": (2.0, 4.0),
        "move_duration": (1.0, 3.0),
    },
}

#: The leaderboard's per-episode score (envs.task.Score): log10(m_pid / m) / log10(m_pid / 1 nm) of the dwell
#: error m [µm]: 0 = `pid` on the same episode, 1 = a dwell error of 1 nm.
SCORE = Score(
    "dwell_error_um",
    "pid",
    0.0,
    kind="log",
    floor=1e-3,
    higher_is_better=False,
    why="The PID is the linear servo that stick-slip leaves with dwell errors of about 0.2 mm on the default "
    "moves and 1 nm (1e-3 µm) the scale of the finest encoder the env models, so a score is the share of the "
    "decades between the two that an agent removes.",
)

#: Physical ranges of the keywords: precision stages of 10 g to 100 kg on linear guides and
#: their friction (LuGre bristle stiffness for micrometre presliding, Stribeck velocities of
#: lubricated contacts), linear-motor forces, encoders, and the rates of a digital servo.
VALIDATORS = {
    "scenario": choice(tuple(SCENARIOS)),
    "reference": choice(("paper", "random", "step")),
    "friction_model": choice(("lugre", "karnopp")),
    "moves": number(1, MAX_MOVES, integer=True),
    "move_length": optional(number_or_range(1e-7, 10.0)),
    "move_duration": optional(number_or_range(0.005, 10.0)),
    "dwell_time": optional(number_or_range(0.01, 10.0)),
    "mass": number_or_range(0.01, 100.0),
    "sigma0": number_or_range(1e3, 1e8),  # presliding F_s/σ0 from 0.1 mm down to sub-µm
    "sigma1": number_or_range(0.0, 1e5),  # up to ≈ 5× critical, 2√(σ0 m)
    "sigma2": number_or_range(0.0, 100.0),
    "coulomb": number_or_range(0.0, 100.0),
    "static": number_or_range(0.0, 100.0),
    "stribeck_velocity": number_or_range(1e-5, 0.1),
    "stick_velocity": number(1e-6, 1e-2),
    "force_limit": number(1.0, 1e4),  # voice coils to large linear motors
    "action_mode": choice(("force", "force_rate")),
    "force_rate_max": number(1.0, 1e7),  # N/s: from a slow servo amplifier to a force step within 0.1 ms at 1 kN
    "disturbance_amplitude": number(0.0, 100.0),
    "disturbance_frequency": number(0.0, 500.0),  # below the slowest physics' Nyquist rate
    "disturbance_noise": number(0.0, 100.0),
    "position_noise_std": number(0.0, 1e-3),  # 1 nm … 1 mm encoders
    "effort_weight": number(0.0, 10.0),
    "runaway_error": optional(number(1e-6, 100.0)),
    "policy_frequency": number(10, 100000, integer=True),
    "simulation_frequency": number(1000, 100000, integer=True),
}
#: Episode metrics that are NaN by documentation: dwells the reference does not have.
MAY_BE_NAN = tuple(f"dwell_{k + 1}_error_um" for k in range(1, REPORTED_DWELLS))


def make_config(kwargs: dict[str, Any]) -> dict[str, Any]:
    """Validated configuration of StickSlip-v0 (defaults ← scenario ← kwargs)."""
    name = "StickSlip-v0"
    config = resolve_config(name, default_config(), VALIDATORS, SCENARIOS, kwargs)
    check_rates(name, config)
    if config["static"][0] < config["coulomb"][1]:
        raise ValueError(
            f"{name}: static={config['static']} is invalid: "
            f"static friction must not be below coulomb={config['coulomb']}"
        )
    for key, value in GENERATED.get(config["reference"], {}).items():
        if config[key] is None:
            config[key] = value
    if config["reference"] != "paper" and config["dwell_time"][0] < 1.0 / config["policy_frequency"]:
        raise ValueError(
            f"{name}: dwell_time={config['dwell_time']} is invalid with policy_frequency={config['policy_frequency']}: "
            "every dwell must last a control period or more, or its error is never measured"
        )
    if config["friction_model"] == "karnopp":
        check_karnopp(name, config)
    return config


def check_karnopp(name: str, config: dict[str, Any]) -> None:
    """Karnopp's friction is explicit in the velocity: its viscous part (sigma2 as F_v) is
    stable for F_v·dt/m ≤ 1, and its stick band catches a coasting mass only if Coulomb
    friction changes the velocity by at most 2 D_v per physics step (dt = 1/simulation_frequency)."""
    dt, mass = 1.0 / config["simulation_frequency"], config["mass"][0]
    viscous = config["sigma2"][1] * dt / mass
    if viscous > 1.0:
        raise ValueError(
            f"{name}: sigma2={config['sigma2']} is invalid with friction_model='karnopp', mass={config['mass']} and "
            f"simulation_frequency={config['simulation_frequency']}: sigma2·dt/mass must be at most 1 "
            f"(got {viscous:.3g}); raise simulation_frequency or use friction_model='lugre'"
        )
    jump = config["coulomb"][1] * dt / mass
    if jump > 2.0 * config["stick_velocity"]:
        raise ValueError(
            f"{name}: stick_velocity={config['stick_velocity']} is invalid with friction_model='karnopp', coulomb="
            f"{config['coulomb']}, mass={config['mass']} and simulation_frequency={config['simulation_frequency']}: "
            f"Coulomb friction changes the velocity by {jump:.3g} m/s per physics step, more than 2·stick_velocity, "
            "so the stick band cannot catch the mass; raise simulation_frequency or stick_velocity"
        )


#: Uniform draws per reset and environment: 4 per move slot, 7 plant parameters, 1 phase.
RESET_DRAWS = 4 * MAX_MOVES + len(PARAMETER_KEYS) + 1


@dataclass
class Episode(BatchState):
    """Per-episode state besides the plant's: the last command and the metrics' running sums and peaks."""

    previous_action: np.ndarray = batch_field((1,))  # previous force command u / force_limit
    square_sum: np.ndarray = batch_field()  # Σ e² of the true error [m²]
    max_error: np.ndarray = batch_field()  # max |e| of the true error [m]
    effort_sum: np.ndarray = batch_field()  # Σ u² of the actuator force [N²]
    dwell_max: np.ndarray = batch_field((MAX_MOVES,))  # max |e| during each dwell [m]
    runaway: np.ndarray = batch_field()  # 1 once the episode has ended on the runaway bound


@dataclass
class StepRecord:
    """What a control period leaves for the reward, the observation and the metrics: the force
    applied, the reference at the period's end, the (noisy) measured tracking error and the rows whose true
    error has passed `runaway_error` (none without the bound)."""

    force: np.ndarray
    t: np.ndarray
    x_ref: np.ndarray
    v_ref: np.ndarray
    a_ref: np.ndarray
    moving: np.ndarray
    error: np.ndarray
    ran_away: np.ndarray


class StickSlipTask(StagedTask):
    """Batched task logic of StickSlip-v0; the single env is a batch of one."""

    def __init__(self, num_envs: int, config: dict[str, Any]):
        self.num_envs = num_envs
        self.config = config
        self.dt = 1.0 / config["policy_frequency"]
        self.n_substeps = config["simulation_frequency"] // config["policy_frequency"]
        self.force_limit = config["force_limit"]
        # A runaway is charged every step it cuts off at the worst reward inside the bound, so ending an episode
        # that way never pays more than staying within it.
        bound = config["runaway_error"]
        self.runaway_cost = (
            0.0 if bound is None else float(ERROR_SCALE.encode(np.array(bound))) + config["effort_weight"]
        )
        self.dt_column = np.full(num_envs, self.dt)
        self.state = PlantState.zeros(num_envs)
        self.streams = rng.seed_states(np.arange(num_envs))
        self.steps = np.zeros(num_envs, dtype=np.int64)
        self.max_steps = np.ones(num_envs, dtype=np.int64)
        self.moves = np.zeros((num_envs, MAX_MOVES, 3))
        self.moves[..., DURATION] = 1.0
        self.params = {key: np.ones(num_envs) for key in PARAMETER_KEYS}
        self.phase = np.zeros(num_envs)
        self.episode = Episode.zeros(num_envs)
        self.observation_layout = OBSERVATION.resolve()
        self.obs = self.observation_layout.zeros(num_envs)
        self.single_action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.single_observation_space = self.observation_layout.space()
        self.primary_metric = SCORE.primary

    # ---------------------------------------------------------------- reset
    def reset(self, index: np.ndarray) -> None:
        """Draw new episodes (reference, plant parameters, disturbance phase) for rows `index`."""
        cfg = self.config
        self.streams[index], u = rng.uniform(self.streams[index], RESET_DRAWS)
        self.moves[index], end_time = self._draw_moves(u[:, : 4 * MAX_MOVES].reshape(-1, MAX_MOVES, 4))
        for k, key in enumerate(PARAMETER_KEYS):
            self.params[key][index] = rng.draw(cfg[key], u[:, 4 * MAX_MOVES + k])
        self.phase[index] = 2.0 * np.pi * u[:, -1]
        self.max_steps[index] = np.maximum(np.round(end_time / self.dt).astype(np.int64), 1)
        self.state.clear(index)
        self.steps[index] = 0
        self.episode.clear(index)
        self.observe(index, None)

    def _draw_moves(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(move tables (n, MAX_MOVES, 3), end times (n,)) from uniforms (n, MAX_MOVES, 4):
        length, sign, duration and the dwell after it per slot; slots beyond `moves` stay
        empty (zero length). The episode ends with the last move's dwell."""
        cfg = self.config
        n = u.shape[0]
        if cfg["reference"] == "paper":
            table = np.zeros((n, MAX_MOVES, 3))
            table[:, :, DURATION] = 1.0
            table[:, :4] = paper_moves()
            return table, np.full(n, 16.0)
        low, high = cfg["move_length"]
        if cfg["reference"] == "step":  # micrometres to millimetres: log-uniform
            length = np.exp(np.log(low) + (np.log(high) - np.log(low)) * u[..., 0])
        else:
            length = rng.draw((low, high), u[..., 0])
        length = length * np.where(u[..., 1] < 0.5, 1.0, -1.0)
        duration = rng.draw(cfg["move_duration"], u[..., 2])
        dwell = rng.draw(cfg["dwell_time"], u[..., 3])
        used = np.arange(MAX_MOVES) < cfg["moves"]
        ends = np.cumsum(duration + dwell, axis=1)
        starts = np.concatenate([np.zeros((n, 1)), ends[:, :-1]], axis=1)
        return np.stack([starts, duration, np.where(used, length, 0.0)], axis=2), ends[:, cfg["moves"] - 1]

    # ---------------------------------------------------------------- step stages
    def _plant_step(self, force: np.ndarray, dt: float) -> None:
        p = self.params
        if self.config["friction_model"] == "lugre":
            lugre = LuGreParams(
                p["sigma0"], p["sigma1"], p["sigma2"], p["coulomb"], p["static"], p["stribeck_velocity"]
            )
            lugre_step(self.state, force, p["mass"], lugre, dt)
        else:
            karnopp = KarnoppParams(p["coulomb"], p["static"], p["sigma2"], self.config["stick_velocity"])
            karnopp_step(self.state, force, p["mass"], karnopp, dt)

    def _disturbance(self, t: np.ndarray, noise: np.ndarray) -> np.ndarray:
        """e_d: a sinusoid of `disturbance_amplitude` plus bounded uniform noise (held per step)."""
        cfg = self.config
        wave = cfg["disturbance_amplitude"] * np.sin(2.0 * np.pi * cfg["disturbance_frequency"] * t + self.phase)
        return wave + cfg["disturbance_noise"] * noise

    def command(self, action: np.ndarray) -> np.ndarray:
        """The force command u / force_limit of a clipped action: the action itself in `force` mode; in
        `force_rate` the previous command plus a·force_rate_max·dt (velocity form: the env integrates), clipped
        to ±1."""
        if self.config["action_mode"] == "force":
            return action
        step = self.config["force_rate_max"] * self.dt / self.force_limit
        return np.clip(self.episode.previous_action + step * action, -1.0, 1.0)

    def advance(self, action: np.ndarray) -> StepRecord:
        """Force → physics substeps under the disturbance; then the reference at the period's end
        and the measured error (encoder noise drawn here, after the disturbance noise)."""
        command = self.command(action)
        force = command[:, 0] * self.force_limit
        cfg = self.config
        if cfg["disturbance_noise"] > 0:
            self.streams, u = rng.uniform(self.streams, 1)
            noise = 2.0 * u[:, 0] - 1.0
        else:
            noise = 0.0
        sub_dt = self.dt / self.n_substeps
        for k in range(self.n_substeps):
            t = self.steps * self.dt + k * sub_dt
            self._plant_step(force - self._disturbance(t, noise), sub_dt)
        self.episode.previous_action[:] = command
        return self._measure(slice(None), (self.steps + 1) * self.dt, force, noisy=True)

    def _measure(self, index: Any, t: np.ndarray, force: np.ndarray, noisy: bool) -> StepRecord:
        """The reference at times `t` and the tracking error of the measured position (rows `index`)."""
        x_ref, v_ref, a_ref, moving = reference(self.moves[index], t)
        position = self.state.position[index]
        bound = self.config["runaway_error"]
        ran_away = np.zeros(len(x_ref), dtype=bool) if bound is None else np.abs(x_ref - position) > bound
        if noisy and self.config["position_noise_std"] > 0:
            self.streams, z = rng.normal(self.streams, 1)
            position = position + self.config["position_noise_std"] * z[:, 0]
        return StepRecord(force, t, x_ref, v_ref, a_ref, moving, x_ref - position, ran_away)

    def reward_terms(self, action: np.ndarray, record: StepRecord) -> dict[str, np.ndarray]:
        return {
            "reward_error": -np.abs(ERROR_SCALE.encode(record.error)),
            "reward_effort": -self.config["effort_weight"] * (record.force / self.force_limit) ** 2,
            "reward_runaway": np.where(record.ran_away, -self.runaway_cost * (self.max_steps - self.steps), 0.0),
        }

    def terminated(self, record: StepRecord) -> np.ndarray:
        return record.ran_away

    def observe(self, index: Any, record: StepRecord | None) -> None:
        """Reference and sensors → scaled observation rows `index`; the observation returned by
        reset (record None) is noise-free."""
        if record is None:
            record = self._measure(index, self.steps[index] * self.dt, np.zeros(len(index)), noisy=False)
        velocity = self.state.velocity[index]
        self.observation_layout.write(
            self.obs,
            index,
            error=record.error,
            error_rate=record.v_ref - velocity,
            reference_position=record.x_ref,
            reference_velocity=record.v_ref,
            reference_accel=record.a_ref,
            velocity=velocity,
            previous_action=self.episode.previous_action[index],
        )

    def accumulate(self, record: StepRecord) -> None:
        """Error statistics of the true position (the whole episode, and the peak of each dwell); effort."""
        episode = self.episode
        episode.effort_sum += record.force * record.force
        true_error = np.abs(record.x_ref - self.state.position)
        episode.square_sum += true_error**2
        episode.max_error = np.maximum(episode.max_error, true_error)
        finished = self.moves[..., START] + self.moves[..., DURATION] <= record.t[:, None] + 1e-12
        used = self.moves[..., LENGTH] != 0.0
        dwell = np.add.reduce(finished & used, axis=1) - 1
        in_dwell = ~record.moving & (dwell >= 0)
        rows = np.arange(self.num_envs)
        column = np.maximum(dwell, 0)
        current = episode.dwell_max[rows, column]
        episode.dwell_max[rows, column] = np.where(in_dwell, np.maximum(current, true_error), current)
        if record.ran_away.any():
            episode.runaway[record.ran_away] = 1.0
            # The dwells a runaway does not reach carry the error it ended with: left at 0 they would read as perfect.
            unreached = used & (np.arange(MAX_MOVES) > dwell[:, None]) & record.ran_away[:, None]
            episode.dwell_max[:] = np.where(
                unreached, np.maximum(episode.dwell_max, true_error[:, None]), episode.dwell_max
            )

    def step_info(self) -> dict[str, np.ndarray]:
        """Per-step info: the control period."""
        return {"dt": self.dt_column.copy()}

    # ---------------------------------------------------------------- metrics
    def episode_metrics(self, index: np.ndarray) -> dict[str, np.ndarray]:
        """Reward-independent metrics in micrometres and newtons for rows `index`."""
        steps = np.maximum(self.steps[index], 1)
        episode = self.episode.take(index)
        dwell = episode.dwell_max * 1e6
        used = self.config["moves"] if self.config["reference"] != "paper" else 4
        metrics = {
            "rms_error_um": np.sqrt(episode.square_sum / steps) * 1e6,
            "max_error_um": episode.max_error * 1e6,
            "dwell_error_um": dwell[:, :used].max(axis=1),
            "final_dwell_error_um": dwell[:, used - 1],
        }
        for k in range(REPORTED_DWELLS):
            metrics[f"dwell_{k + 1}_error_um"] = dwell[:, k] if k < used else np.full(len(index), np.nan)
        metrics["control_effort"] = np.sqrt(episode.effort_sum / steps)
        metrics["runaway"] = episode.runaway.copy()
        return metrics

    def trace_signals(self) -> dict[str, np.ndarray]:
        """True physical signals for plots: not seen by controllers."""
        t = self.steps * self.dt
        x_ref, _, _, _ = reference(self.moves, t)
        return {
            "time": t,
            "position": self.state.position.copy(),
            "reference": x_ref,
            "error_um": (x_ref - self.state.position) * 1e6,
            "velocity": self.state.velocity.copy(),
            "force": self.episode.previous_action[:, 0] * self.force_limit,
        }

    def render_frame(self, i: int) -> np.ndarray:
        from envs.render.stick_slip import render_frame

        return render_frame(self, i)


def make_task(num_envs: int, kwargs: dict[str, Any]) -> StickSlipTask:
    return StickSlipTask(num_envs, make_config(kwargs))


class StickSlipEnv(TaskEnv):
    """
    ## Description

    High-precision positioning of a 1-DOF mass with stick-slip friction (Jeon & Jeon 2000,
    docs/design.md#stickslip-v0): m ẍ + F + e_d = u. Near zero velocity the friction (LuGre, eqs. 33–35, or
    Karnopp, eqs. 2–6) sticks, so a linear controller leaves a positioning error in every
    dwell. The paper's adaptive friction compensation (eqs. 11–21, the `adaptive` baseline)
    estimates mass and friction online and adds a nonlinear term P(E) = |E|^a sgn(E) that
    enlarges the control for small errors.

    Physics (envs.core.plants.friction): LuGre with an exact bristle update driven by the new velocity
    (stable and accurate at the 0.1 ms physics step where explicit schemes need 3 µs; with no
    force a step never adds to ½mv² + ½σ0z² where the model itself does not), or Karnopp with
    a stick band;
    parameters from Table 1, drawn per episode from their keywords. References
    (envs.core.plants.positioning): cycloidal moves (sinusoidal acceleration) with dwells between.

    ## Action Space

    `Box(-1, 1, (1,), float32)`, by `action_mode` (highway-env's action types):

    - `"force"` (default): the actuator force u = a·`force_limit` (100 N).
    - `"force_rate"`: the force's rate of change, u_k = clip(u_(k−1) + a·`force_rate_max`·dt, ±`force_limit`)
      with u = 0 at the start (the velocity form of a digital servo: the env integrates the command, so a policy
      of the error alone has integral action); `force_rate_max` 2,000 N/s is 2 N per 1 ms period, several times
      the jerk of the fastest default move on 1 kg.

    The baselines command the force (`force` mode); a scoreboard builds them their own env beside an agent of
    another mode. Values outside [−1, 1] are clipped; NaN or inf raise `ValueError`.

    ## Observation Space

    `Box(-high, high, (7,), float32)`, clipped to the bounds below. Errors and velocities are
    log-scaled, sign(x)·log10(1 + |x|/unit)/decades (unit 1 µm or 1 µm/s; 6 decades for the
    error, 7 for velocities), so 1 µm and 1 m both give a signal. The blocks in vector order (an
    entry is the physical value after its scaling; `env.observation_layout.decode(obs)` gives the
    values back by name, which the baselines use):

    | Observation | Name | Width | Unit | Scaling | Bound |
    |---|---|---|---|---|---|
    | tracking error e = x_d − x (measured position) | `error` | 1 | m | sgn(x) log10(1 + abs(x)/1e-06) / 6 | ±1.5 |
    | error rate ė | `error_rate` | 1 | m/s | sgn(x) log10(1 + abs(x)/1e-06) / 7 | ±1.5 |
    | reference position x_d | `reference_position` | 1 | m | / 10 | ±5 |
    | reference velocity ẋ_d | `reference_velocity` | 1 | m/s | / 10 | ±5 |
    | reference acceleration ẍ_d | `reference_accel` | 1 | m/s² | / 20 | ±5 |
    | velocity v | `velocity` | 1 | m/s | sgn(x) log10(1 + abs(x)/1e-06) / 7 | ±1.5 |
    | previous force command u / force_limit (`force` mode: the clipped action) | `previous_action` | 1 | – | 1 | ±1 |

    ## Rewards

    Per step: −log10(1 + |e|/1 µm)/6 (`info["reward_error"]`: 0 at zero error, −0.05 at
    1 µm, −0.5 at 1 mm) minus `effort_weight`·(u/`force_limit`)² (`info["reward_effort"]`, weight 1e-3; in
    `force` mode u/`force_limit` is the clipped action). With `runaway_error` set, the step the true error passes
    it ends the episode and charges `info["reward_runaway"]`: every step cut off at the worst reward inside the
    bound, so running away never pays (a training aid: without it a runaway mass saturates the log error and
    gives the policy no gradient back; the default has no bound, and the leaderboard scores on the default).

    ## Starting State

    At rest at x = 0 on the reference's start, bristles relaxed; the first observation is
    noise-free. The reference (`reference`), the plant's parameters and the disturbance's
    phase are drawn per episode.

    ## Episode End

    Truncation at the end of the last move's dwell (16 s for `reference="paper"`); termination only
    on the runaway bound, if `runaway_error` is set. At the last step `info["episode_metrics"]` holds `rms_error_um`,
    `max_error_um` (true position, over the episode), `dwell_error_um` (max |e| during any
    dwell), `final_dwell_error_um`, `dwell_1_error_um` … `dwell_4_error_um` (NaN for dwells
    the reference does not have), `control_effort` (RMS force, N) and `runaway` (1 if the episode
    ended on the runaway bound: the dwells it did not reach then carry the error it ended with). There is no
    physical-limit oracle: zero error is the ideal.

    ## Score

    `SCORE` (`envs.task.Score`, for leaderboards), on a log scale since zero error has no finite
    ratio: per episode log10(m_ref / m) / log10(m_ref / 1e-3 µm), m the dwell_error_um (µm) and
    m_ref the `pid` baseline's on the same episode: 0 is the PID, 1 a dwell error of 1 nm, the
    finest encoder resolution the env models (`position_noise_std` ≥ 1 nm); each decade of error
    removed adds the same. Score `scenario="test"` (held out) for generalisation, `default` with
    seeds from 1000 for the in-distribution test set.

    ## Arguments

    | Keyword | Default | Meaning | Allowed |
    |---|---|---|---|
    | `scenario` | `"default"` | `"default"` (random moves, 1 kHz control), `"paper"` (eq. 36, 10 kHz control as in the paper), `"step"` (µm–mm point-to-point moves), `"test"` (the held-out test set: mass 0.5–2 kg, F_c 0.5–1.5 N, F_s 1.5–2.5 N, moves of 2–4 m over 1–3 s) | the listed values |
    | `reference` | `"random"` | `"paper"` (eq. 36, T = 16 s), `"random"`, `"step"` | the listed values |
    | `friction_model` | `"lugre"` | `"lugre"` or `"karnopp"` | the listed values |
    | `moves` | 4 | moves of a generated reference | integer [1, 8] |
    | `move_length`, `move_duration`, `dwell_time` | per reference | random: (0.01, 2) m, (0.5, 2) s, (0.5, 2) s; step: (1e-6, 1e-3) m log-uniform, (0.02, 0.2) s, (0.3, 0.6) s | `None`, [1e-7, 10] m, [0.005, 10] s, [0.01, 10] s and ≥ 1/`policy_frequency`, or pairs within |
    | `mass` | 1.0 | m in kg (Table 1) | [0.01, 100] |
    | `sigma0`, `sigma1`, `sigma2` | 1e5, √1e5, 0.4 | LuGre stiffness [N/m], bristle damping, viscous friction [N s/m] | [1e3, 1e8], [0, 1e5], [0, 100] |
    | `coulomb`, `static`, `stribeck_velocity` | 1, 1.5, 0.001 | F_c, F_s [N], v_s [m/s] (Karnopp uses F_c, F_s and σ2 as F_v) | [0, 100], [0, 100] with static ≥ coulomb, [1e-5, 0.1] |
    | `stick_velocity` | 0.000855 | Karnopp's stick band D_v [m/s] | [1e-6, 0.01] |
    | `force_limit` | 100 | actuator force limit [N] [assumed] | [1, 1e4] |
    | `action_mode` | `"force"` | what the action commands: the force, or its rate (`"force_rate"`) | the listed values |
    | `force_rate_max` | 2000 | the force rate at a = ±1 in `force_rate` mode [N/s] | [1, 1e7] |
    | `disturbance_amplitude`, `disturbance_frequency` | 0, 1 | e_d sinusoid [N, Hz] | [0, 100], [0, 500] |
    | `disturbance_noise` | 0 | bounded uniform e_d noise ±N, held per control step | [0, 100] |
    | `position_noise_std` | 0 | encoder noise on the measured position [m] | [0, 1e-3] |
    | `effort_weight` | 1e-3 | weight of the effort penalty | [0, 10] |
    | `runaway_error` | `None` | true error [m] past which an episode ends as a runaway (`None`: never) | `None` or [1e-6, 100] |
    | `policy_frequency`, `simulation_frequency` | 1000, 10000 | control and physics rates in Hz, a whole multiple | integer [10, 1e5], integer [1e3, 1e5] |

    Every plant parameter takes a number or a (lo, hi) range drawn per episode. Invalid or
    unknown keywords raise `ValueError` naming the key, the value and the allowed range; so
    do `static` below `coulomb`, a `dwell_time` shorter than the control period, and, with
    `friction_model="karnopp"` (explicit in the velocity), sigma2·dt/mass > 1 or a Coulomb
    velocity change per physics step coulomb·dt/mass above 2·`stick_velocity` (dt =
    1/`simulation_frequency`, at the ranges' worst ends). No buffer grows with a keyword.

    ## Vectorized environment

    `gym.make_vec("chassis/StickSlip-v0", num_envs=N, vectorization_mode="vector_entry_point")`
    returns `StickSlipVectorEnv`: the same batched core with N rows, same-step autoreset.
    Sub-env i reset with seed s behaves exactly like this env reset with seed s + i.

    ## Version History

    * v0: initial version.
    """

    make_task = staticmethod(make_task)


class StickSlipVectorEnv(TaskVectorEnv):
    """Native batched StickSlip-v0 (see `StickSlipEnv` for the task). Same-step autoreset."""

    make_task = staticmethod(make_task)
