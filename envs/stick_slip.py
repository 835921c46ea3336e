"""chassis/StickSlip-v0: micrometre positioning of a mass with stick-slip friction."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from envs.batched import TaskEnv, TaskVectorEnv, box
from envs.config import check_rates, choice, number, number_or_range, optional, resolve_config
from envs.core import rng
from envs.core.plants.friction import KarnoppParams, LuGreParams, PlantState, karnopp_step, lugre_step
from envs.core.plants.positioning import DURATION, LENGTH, START, paper_moves, reference

#: Error scale of the observation and the reward: errors are seen as log10(1 + |e|/1 µm).
ERROR_UNIT = 1e-6
#: Decades of error the observation spans (1 µm … 1 m ↦ 0.05 … 1).
ERROR_DECADES = 6.0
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
METRIC_NAMES = (
    "rms_error_um",
    "max_error_um",
    "dwell_error_um",
    "final_dwell_error_um",
    *(f"dwell_{k + 1}_error_um" for k in range(REPORTED_DWELLS)),
    "control_effort",
)


#: Keywords that shape the observation or action space: none in this env.
OBSERVATION_KEYWORDS: tuple[str, ...] = ()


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
        "disturbance_amplitude": 0.0,
        "disturbance_frequency": 1.0,
        "disturbance_noise": 0.0,
        "position_noise_std": 0.0,
        "effort_weight": 1e-3,
        "policy_frequency": 1000,
        "simulation_frequency": 10000,
    }


SCENARIOS: dict[str, dict[str, Any]] = {
    "default": {},
    # Jeon-2000: eq. 36 with T = 16 s, controller and plant at 10 kHz (0.1 ms).
    "paper": {"reference": "paper", "policy_frequency": 10000, "simulation_frequency": 10000},
    "step": {"reference": "step"},
}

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
    "disturbance_amplitude": number(0.0, 100.0),
    "disturbance_frequency": number(0.0, 500.0),  # below the slowest physics' Nyquist rate
    "disturbance_noise": number(0.0, 100.0),
    "position_noise_std": number(0.0, 1e-3),  # 1 nm … 1 mm encoders
    "effort_weight": number(0.0, 10.0),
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
            f"{name}: static={config['static']} is invalid: static friction must not be below coulomb={config['coulomb']}"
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


def log_scale(value: np.ndarray, unit: float, decades: float) -> np.ndarray:
    """sign(x)·log10(1 + |x|/unit)/decades: micrometres and metres on one observation axis."""
    return np.sign(value) * np.log10(1.0 + np.abs(value) / unit) / decades


def log_unscale(scaled: np.ndarray, unit: float, decades: float) -> np.ndarray:
    """The inverse of `log_scale` (what a controller reading the observation computes)."""
    return np.sign(scaled) * (10.0 ** (np.abs(scaled) * decades) - 1.0) * unit


#: Velocity scale of the observation: 1 µm/s … 10 m/s on 7 decades.
VELOCITY_UNIT, VELOCITY_DECADES = 1e-6, 7.0
#: Uniform draws per reset and environment: 4 per move slot, 7 plant parameters, 1 phase.
RESET_DRAWS = 4 * MAX_MOVES + len(PARAMETER_KEYS) + 1


class StickSlipTask:
    """Batched task logic of StickSlip-v0; the single env is a batch of one."""

    def __init__(self, num_envs: int, config: dict[str, Any]):
        self.num_envs = num_envs
        self.config = config
        self.dt = 1.0 / config["policy_frequency"]
        self.n_substeps = config["simulation_frequency"] // config["policy_frequency"]
        self.force_limit = config["force_limit"]
        self.dt_column = np.full(num_envs, self.dt)
        self.state = PlantState.zeros(num_envs)
        self.streams = rng.seed_states(np.arange(num_envs))
        self.steps = np.zeros(num_envs, dtype=np.int64)
        self.max_steps = np.ones(num_envs, dtype=np.int64)
        self.moves = np.zeros((num_envs, MAX_MOVES, 3))
        self.moves[..., DURATION] = 1.0
        self.params = {key: np.ones(num_envs) for key in PARAMETER_KEYS}
        self.phase = np.zeros(num_envs)
        self.prev_action = np.zeros((num_envs, 1))
        self.error = np.zeros(num_envs)
        self.square_sum, self.max_error, self.effort_sum = np.zeros(num_envs), np.zeros(num_envs), np.zeros(num_envs)
        self.dwell_max = np.zeros((num_envs, MAX_MOVES))
        self.obs = np.zeros((num_envs, 7), dtype=np.float32)
        self.obs_high = np.array([1.5, 1.5, 5.0, 5.0, 5.0, 1.5, 1.0], dtype=np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.single_observation_space = box(self.obs_high)
        self.primary_metric = ("dwell_error_um", -1.0)

    # ---------------------------------------------------------------- reset
    def seed(self, index: np.ndarray, seeds: np.ndarray) -> None:
        self.streams[index] = rng.seed_states(seeds)

    def reset(self, index: np.ndarray) -> None:
        """Draw new episodes (reference, plant parameters, disturbance phase) for rows `index`."""
        cfg = self.config
        self.streams[index], u = rng.uniform(self.streams[index], RESET_DRAWS)
        self.moves[index], end_time = self._draw_moves(u[:, : 4 * MAX_MOVES].reshape(-1, MAX_MOVES, 4))
        for k, key in enumerate(PARAMETER_KEYS):
            self.params[key][index] = rng.draw(cfg[key], u[:, 4 * MAX_MOVES + k])
        self.phase[index] = 2.0 * np.pi * u[:, -1]
        self.max_steps[index] = np.maximum(np.round(end_time / self.dt).astype(np.int64), 1)
        for array in (
            self.state.position,
            self.state.velocity,
            self.state.bristle,
            self.steps,
            self.error,
            self.square_sum,
            self.max_error,
            self.effort_sum,
        ):
            array[index] = 0
        self.prev_action[index] = 0.0
        self.dwell_max[index] = 0.0
        self._observe(index, reset=True)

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

    # ---------------------------------------------------------------- step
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

    def step(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Advance all rows by one control period; (obs, reward, terminated, truncated, components)."""
        action = np.clip(action, -1.0, 1.0)
        force = action[:, 0] * self.force_limit
        cfg = self.config
        noisy = cfg["disturbance_noise"] > 0
        if noisy:
            self.streams, u = rng.uniform(self.streams, 1)
            noise = 2.0 * u[:, 0] - 1.0
        else:
            noise = 0.0
        sub_dt = self.dt / self.n_substeps
        for k in range(self.n_substeps):
            t = self.steps * self.dt + k * sub_dt
            self._plant_step(force - self._disturbance(t, noise), sub_dt)
        self.steps += 1
        self.prev_action = action
        self.effort_sum += force * force
        self._observe(slice(None))
        error_term = -np.abs(log_scale(self.error, ERROR_UNIT, ERROR_DECADES))
        effort_term = -cfg["effort_weight"] * action[:, 0] ** 2
        truncated = self.steps >= self.max_steps
        parts = {"reward_error": error_term, "reward_effort": effort_term}
        return self.obs, error_term + effort_term, np.zeros_like(truncated), truncated, parts

    def _observe(self, index: Any, reset: bool = False) -> None:
        """Reference and sensors → scaled observation; error statistics (rows `index`)."""
        t = self.steps[index] * self.dt
        x_ref, v_ref, a_ref, moving = reference(self.moves[index], t)
        position = self.state.position[index]
        if not reset and self.config["position_noise_std"] > 0:
            self.streams, z = rng.normal(self.streams, 1)
            position = position + self.config["position_noise_std"] * z[:, 0]
        error = x_ref - position
        error_rate = v_ref - self.state.velocity[index]
        self.error[index] = error
        if not reset:
            true_error = np.abs(x_ref - self.state.position[index])
            self.square_sum[index] += true_error**2
            self.max_error[index] = np.maximum(self.max_error[index], true_error)
            finished = self.moves[index][..., START] + self.moves[index][..., DURATION] <= t[:, None] + 1e-12
            used = self.moves[index][..., LENGTH] != 0.0
            dwell = np.add.reduce(finished & used, axis=1) - 1
            in_dwell = ~moving & (dwell >= 0)
            rows = np.arange(self.num_envs)[index]
            column = np.maximum(dwell, 0)
            current = self.dwell_max[rows, column]
            self.dwell_max[rows, column] = np.where(in_dwell, np.maximum(current, true_error), current)
        obs = self.obs
        obs[index, 0] = log_scale(error, ERROR_UNIT, ERROR_DECADES)
        obs[index, 1] = log_scale(error_rate, VELOCITY_UNIT, VELOCITY_DECADES)
        obs[index, 2] = x_ref / POSITION_SCALE
        obs[index, 3] = v_ref / VELOCITY_SCALE
        obs[index, 4] = a_ref / ACCEL_SCALE
        obs[index, 5] = log_scale(self.state.velocity[index], VELOCITY_UNIT, VELOCITY_DECADES)
        obs[index, 6] = self.prev_action[index, 0]
        np.minimum(obs, self.obs_high, out=obs)
        np.maximum(obs, -self.obs_high, out=obs)

    def step_info(self) -> dict[str, np.ndarray]:
        """Per-step info: the control period."""
        return {"dt": self.dt_column.copy()}

    # ---------------------------------------------------------------- metrics
    def episode_metrics(self, index: np.ndarray) -> dict[str, np.ndarray]:
        """Reward-independent metrics in micrometres and newtons for rows `index`."""
        steps = np.maximum(self.steps[index], 1)
        dwell = self.dwell_max[index] * 1e6
        used = self.config["moves"] if self.config["reference"] != "paper" else 4
        metrics = {
            "rms_error_um": np.sqrt(self.square_sum[index] / steps) * 1e6,
            "max_error_um": self.max_error[index] * 1e6,
            "dwell_error_um": dwell[:, :used].max(axis=1),
            "final_dwell_error_um": dwell[:, used - 1],
        }
        for k in range(REPORTED_DWELLS):
            metrics[f"dwell_{k + 1}_error_um"] = dwell[:, k] if k < used else np.full(len(index), np.nan)
        metrics["control_effort"] = np.sqrt(self.effort_sum[index] / steps)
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
            "force": self.prev_action[:, 0] * self.force_limit,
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

    `Box(-1, 1, (1,), float32)`: the actuator force as a fraction of `force_limit` (100 N).
    Values outside [−1, 1] are clipped; NaN or inf raise `ValueError`.

    ## Observation Space

    `Box(-high, high, (7,), float32)`, clipped to the bounds. Errors and velocities are
    log-scaled, sign(x)·log10(1 + |x|/unit)/decades, so 1 µm and 1 m both give a signal:

    | Index | Observation | Unit | Scaling | Bound |
    |---|---|---|---|---|
    | 0 | tracking error e = x_d − x (measured position) | m | log, unit 1 µm, / 6 decades | ±1.5 |
    | 1 | error rate ė | m/s | log, unit 1 µm/s, / 7 decades | ±1.5 |
    | 2 | reference position x_d | m | / 10 | ±5 |
    | 3 | reference velocity ẋ_d | m/s | / 10 | ±5 |
    | 4 | reference acceleration ẍ_d | m/s² | / 20 | ±5 |
    | 5 | velocity v | m/s | log, unit 1 µm/s, / 7 decades | ±1.5 |
    | 6 | previous (clipped) action | – | 1 | ±1 |

    `envs.stick_slip.log_unscale` inverts the scaling (the baselines use it).

    ## Rewards

    Per step: −log10(1 + |e|/1 µm)/6 (`info["reward_error"]`: 0 at zero error, −0.05 at
    1 µm, −0.5 at 1 mm) minus `effort_weight`·a² (`info["reward_effort"]`, weight 1e-3).

    ## Starting State

    At rest at x = 0 on the reference's start, bristles relaxed; the first observation is
    noise-free. The reference (`reference`), the plant's parameters and the disturbance's
    phase are drawn per episode.

    ## Episode End

    Truncation at the end of the last move's dwell (16 s for `reference="paper"`); no
    termination. At the last step `info["episode_metrics"]` holds `rms_error_um`,
    `max_error_um` (true position, over the episode), `dwell_error_um` (max |e| during any
    dwell), `final_dwell_error_um`, `dwell_1_error_um` … `dwell_4_error_um` (NaN for dwells
    the reference does not have) and `control_effort` (RMS force, N). There is no
    physical-limit oracle: zero error is the ideal.

    ## Arguments

    | Keyword | Default | Meaning | Allowed |
    |---|---|---|---|
    | `scenario` | `"default"` | `"default"` (random moves, 1 kHz control), `"paper"` (eq. 36, 10 kHz control as in the paper), `"step"` (µm–mm point-to-point moves) | the listed values |
    | `reference` | `"random"` | `"paper"` (eq. 36, T = 16 s), `"random"`, `"step"` | the listed values |
    | `friction_model` | `"lugre"` | `"lugre"` or `"karnopp"` | the listed values |
    | `moves` | 4 | moves of a generated reference | integer [1, 8] |
    | `move_length`, `move_duration`, `dwell_time` | per reference | random: (0.01, 2) m, (0.5, 2) s, (0.5, 2) s; step: (1e-6, 1e-3) m log-uniform, (0.02, 0.2) s, (0.3, 0.6) s | `None`, [1e-7, 10] m, [0.005, 10] s, [0.01, 10] s and ≥ 1/`policy_frequency`, or pairs within |
    | `mass` | 1.0 | m in kg (Table 1) | [0.01, 100] |
    | `sigma0`, `sigma1`, `sigma2` | 1e5, √1e5, 0.4 | LuGre stiffness [N/m], bristle damping, viscous friction [N s/m] | [1e3, 1e8], [0, 1e5], [0, 100] |
    | `coulomb`, `static`, `stribeck_velocity` | 1, 1.5, 0.001 | F_c, F_s [N], v_s [m/s] (Karnopp uses F_c, F_s and σ2 as F_v) | [0, 100], [0, 100] with static ≥ coulomb, [1e-5, 0.1] |
    | `stick_velocity` | 0.000855 | Karnopp's stick band D_v [m/s] | [1e-6, 0.01] |
    | `force_limit` | 100 | actuator force limit [N] [assumed] | [1, 1e4] |
    | `disturbance_amplitude`, `disturbance_frequency` | 0, 1 | e_d sinusoid [N, Hz] | [0, 100], [0, 500] |
    | `disturbance_noise` | 0 | bounded uniform e_d noise ±N, held per control step | [0, 100] |
    | `position_noise_std` | 0 | encoder noise on the measured position [m] | [0, 1e-3] |
    | `effort_weight` | 1e-3 | weight of the effort penalty | [0, 10] |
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
