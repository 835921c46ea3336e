"""Clipped-optimal LQ preview control of the semi-active front axle (PreviewSuspension-v0).

`lq_preview`: optimal linear preview control (Tomizuka-1976; Hać-1992) on the half-car
linearised at rest (docs/design.md#tractor-half-car, `linear_matrices`), its force clipped to
what the semi-active damper can give (Tseng–Hedrick-1994).

**Plant** (continuous, then zero-order hold over the control period dt): x = (y, θ, z_f, ẏ, θ̇, ż_f),
M q̈ + C q̇ + K q = e_f (k_t r_f + c_t ṙ_f) + e_r (k_t r_r + c_t ṙ_r) − ∂s/∂q F, with F the damper
force on the body (F = c ṡ, compression s = z_f − y − aθ: the plant's sign, F_s = F_spring + c ṡ),
r_f, r_r the road under the front and rear tyres; the linearised spring is the gas spring's
stiffness at rest, C holds only the tyre damping (the damper is all in F).

**Preview** (Tomizuka-1976: the previewed road as a shift register in the discrete LQ problem;
Hać-1992: the half-car, the rear wheel's input the front's delayed by the wheelbase, L/V): the register w
holds the road at the positions p_j = (j − j₀) Δ relative to the front axle, Δ = V dt, from behind the rear axle
(p₀ < −L) to the preview horizon; each step it shifts by one (w_j⁺ = w_{j+1}, the new far sample
unknown: zero-mean white). The road inputs of a step are linear in w: the step's mean height and
its rate at the front (p = 0, Δ) and at the rear (p = −L, −L + Δ, interpolated).

**LQ** on X = (x, w): minimise Σ z'Q z + ρ (F/F₀)², z = (a_b, ΔF_t/F₀, s/s_max) with a_b = ÿ + aθ̈
the body acceleration above the front axle (the env's comfort metric), ΔF_t the front tyre's
dynamic force over its static load F₀, s/s_max the stroke over the travel (Hać-1992's comfort,
road-holding and working-space terms). z has a feed-through of F and of w (the body
acceleration depends on the force and the rear tyre), so the cost has a cross term; the
discrete Riccati equation (scipy `solve_discrete_are`, `envs.core.control.linear.lq_gain`) is
solved offline at construction, for each design speed: K = (R̃ + B'PB)⁻¹(B'PA + N'). The optimal
force (Tomizuka-1976's structure) is feedback plus feed-forward, F* = −K_x x̂ − Σ_j K_w,j w_j.
[The papers' equation numbers are not given here: their texts were not at hand to check.]

**Clipped optimal** (Tseng–Hedrick-1994): the damper follows F* where it can,
c = clip(F*/ṡ, c_min, c_max) when F*·ṡ > 0, else c_min; the valve is asked for c through the inverse
valve map (`command_for_damping`).

**Non-privileged state and road.** The state x̂ comes from a steady-state Kalman filter on the same
linear model (`envs.core.control.linear.KalmanObserver`) measuring the deflection, its rate, the
pitch rate, the body and the axle accelerometers, with the damper force c ṡ from the controller's
own replica of the valve (`valve_response` on the commands it sent: the valve map, lag and
hysteresis are the tractor's public data) and the road from the map below. The road comes only
from the LiDAR scans as the agent sees them (noise, scan age): each scan, taken V·age behind the
front axle's present position, is relative to the road under the axle at its instant, so it is
levelled onto a road map along the travel by its mean difference from the map where they overlap,
and averaged into it (up to `map_average` scans per cell: the 3 mm noise falls by √n). The
register reads the map (the road already passed by the front axle is its memory; beyond the
newest scan the last height is held).

**Design point.** dt = the env's control period; the speeds of the env's `speed_kmh` (one design
for a fixed speed, a grid of `speed_step_kmh` over a range; each row uses the nearest). Weights
(defaults, `LQWeights`): body acceleration 1 (m/s²)⁻², tyre force 1, stroke 0.1 (the env's reward
weights), effort ρ = 0 (the force is still weighted through the body acceleration's feed-through,
R̃ = D'QD > 0, and the damper's range bounds it anyway); preview horizon `preview_time` (limited to the scan's
reach minus one LiDAR period's travel).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from baselines.suspension import _DampingController
from envs.core.control.linear import KalmanObserver, kalman_gain, lq_gain, zero_order_hold
from envs.core.plants.halfcar import (
    TractorParams,
    ValveState,
    command_for_damping,
    current_for_damping,
    damping_from_current,
    gas_spring,
    linear_matrices,
    semi_active_damping,
    valve_response,
)

#: Road inputs of a step, in this order: front height and rate, rear height and rate.
ROAD_INPUTS = 4


@dataclass(frozen=True)
class LQWeights:
    """Cost weights: body acceleration above the front axle [(m/s²)⁻²], front tyre dynamic force
    over its static load, stroke over the travel, damper force over the front tyre's static load."""

    body_accel: float = 1.0
    tire_force: float = 1.0
    stroke: float = 0.1
    effort: float = 0.0


@dataclass(frozen=True)
class ObserverNoise:
    """Kalman filter design noises (standard deviations): road height [m] and rate [m/s] errors
    of the map, damper force [N] (model error of c ṡ and the spring), and the measurements:
    deflection [m], its rate [m/s], pitch rate [rad/s], body and axle accelerations [m/s²]."""

    road: float = 1e-3
    road_rate: float = 0.02
    force: float = 200.0
    deflection: float = 2e-4
    deflection_rate: float = 5e-3
    pitch_rate: float = 2e-3
    body_accel: float = 0.05
    axle_accel: float = 0.5


@dataclass(frozen=True)
class HalfCarModel:
    """The linearised half-car in state space: ẋ = A x + B F + E ρ, ρ = (r_f, ṙ_f, r_r, ṙ_r), and its
    outputs (rows of [x, F, ρ]): body acceleration above the front axle, axle acceleration, front
    tyre dynamic force, deflection, deflection rate, pitch rate."""

    system: np.ndarray
    force: np.ndarray
    road: np.ndarray
    outputs: dict[str, np.ndarray]


def halfcar_model(params: TractorParams) -> HalfCarModel:
    """Continuous state-space model from `linear_matrices` (gas spring's stiffness at rest, no damper)."""
    a, b = params.cg_to_front, params.cg_to_rear
    k_spring = params.linear_stiffness if params.spring_model == "linear" else gas_spring(params).stiffness
    mass, damp, stiff = linear_matrices(params, 0.0, k_spring)
    k_t, c_t = params.tire_stiffness, params.tire_damping
    front_vec = np.array([-1.0, -a, 1.0])  # ∂s/∂q
    rear_vec = np.array([1.0, -b, 0.0])  # ∂(y − bθ)/∂q
    tire_vec = np.array([0.0, 0.0, 1.0])
    inverse = np.linalg.inv(mass)
    system = np.block([[np.zeros((3, 3)), np.eye(3)], [-inverse @ stiff, -inverse @ damp]])
    force = np.concatenate([np.zeros(3), -inverse @ front_vec])[:, None]
    road_forces = np.stack([k_t * tire_vec, c_t * tire_vec, k_t * rear_vec, c_t * rear_vec], axis=1)
    road = np.vstack([np.zeros((3, ROAD_INPUTS)), inverse @ road_forces])
    full = np.hstack([system, force, road])  # [x, F, ρ] → ẋ
    columns = 6 + 1 + ROAD_INPUTS  # output rows are over [x, F, ρ]

    def row(weights: dict[int, float]) -> np.ndarray:
        out = np.zeros(columns)
        out[list(weights)] = list(weights.values())
        return out

    outputs = {
        "body_accel": full[3] + a * full[4],
        "axle_accel": full[5],
        # k_t (r_f − z_f) + c_t (ṙ_f − ż_f): columns z_f, ż_f, r_f, ṙ_f.
        "tire_force": row({2: -k_t, 5: -c_t, 7: k_t, 8: c_t}),
        "deflection": row(dict(enumerate(front_vec))),
        "deflection_rate": row({3 + i: v for i, v in enumerate(front_vec)}),
        "pitch_rate": row({4: 1.0}),
    }
    return HalfCarModel(system, force, road, outputs)


@dataclass(frozen=True)
class PreviewDesign:
    """One design speed: register positions p [m] relative to the front axle (J,), the
    road-input map P (4, J) of a step, gains on the state (6,) and on the register (J,) [N]."""

    speed: float
    positions: np.ndarray
    road_map: np.ndarray
    state_gain: np.ndarray
    preview_gain: np.ndarray


def interpolation_row(positions: np.ndarray, at: float) -> np.ndarray:
    """Weights on the register values at `positions` (uniform) that interpolate the road at `at`."""
    spacing = positions[1] - positions[0]
    index = int(np.floor((at - positions[0]) / spacing))
    frac = (at - positions[index]) / spacing
    weights = np.zeros(positions.size)
    weights[index], weights[index + 1] = 1.0 - frac, frac
    return weights


def road_input_map(positions: np.ndarray, wheelbase: float, dt: float) -> np.ndarray:
    """P (4, J): the step's mean road height and its rate under the front (p = 0 → Δ) and rear
    (p = −L → −L + Δ) tyres, as weights on the register."""
    spacing = positions[1] - positions[0]
    rows = []
    for start in (0.0, -wheelbase):
        here, ahead = interpolation_row(positions, start), interpolation_row(positions, start + spacing)
        rows += [0.5 * (here + ahead), (ahead - here) / dt]
    return np.array(rows)


def design_preview(
    model: HalfCarModel, params: TractorParams, speed: float, dt: float, horizon: float, weights: LQWeights
) -> PreviewDesign:
    """Discrete LQ preview design at speed V [m/s] with preview `horizon` [m] (Tomizuka-1976, Hać-1992)."""
    spacing = speed * dt
    behind = int(np.ceil(params.wheelbase / spacing)) + 1
    ahead = max(int(np.floor(horizon / spacing)), 1)
    positions = spacing * np.arange(-behind, ahead + 1)
    count = positions.size
    road_map = road_input_map(positions, params.wheelbase, dt)
    static = params.front_tire_load
    phi, gamma = zero_order_hold(model.system, np.hstack([model.force * static, model.road]), dt)
    gamma_force, gamma_road = gamma[:, :1], gamma[:, 1:]
    n = 6 + count
    system = np.zeros((n, n))
    system[:6, :6], system[:6, 6:] = phi, gamma_road @ road_map
    system[6 + np.arange(count - 1), 7 + np.arange(count - 1)] = 1.0  # the shift register
    inputs = np.vstack([gamma_force, np.zeros((count, 1))])
    # Cost outputs z = H X + D u (u = F/F₀): rows over [x, F, ρ] mapped onto [x, w] and u.
    out = model.outputs
    scales = {"body_accel": 1.0, "tire_force": 1.0 / static, "deflection": 1.0 / params.travel}
    weight = {"body_accel": weights.body_accel, "tire_force": weights.tire_force, "deflection": weights.stroke}
    h_rows, d_rows, q = [], [], []
    for key, scale in scales.items():
        r = out[key] * scale
        h_rows.append(np.concatenate([r[:6], r[7:] @ road_map]))
        d_rows.append([r[6] * static])
        q.append(weight[key])
    h, d, q = np.array(h_rows), np.array(d_rows), np.diag(q)
    state_weight = h.T @ q @ h
    cross = h.T @ q @ d
    input_weight = d.T @ q @ d + weights.effort
    gain = lq_gain(system, inputs, state_weight, input_weight, cross)[0] * static
    return PreviewDesign(speed, positions, road_map, gain[:6], gain[6:])


class RoadMap:
    """Batched road map along the travel ξ [m], levelled from LiDAR scans (ring buffer of cells
    of `cell` m). A scan taken at ξ_s gives heights at ξ_s + d relative to the road at ξ_s; it is
    levelled by its mean difference from the map on the cells both cover, then averaged into the
    map (each cell the mean of its last `average` scans' values, a running mean capped there)."""

    def __init__(self, distances: np.ndarray, length: float, cell: float, average: int):
        self.distances, self.cell, self.average = distances, cell, average
        self.size = int(np.ceil(length / cell))
        self.span = int(np.floor((distances[-1] - distances[0]) / cell))
        self.values = np.zeros((0, self.size))
        self.counts = np.zeros((0, self.size))
        self.newest = np.zeros(0, dtype=np.int64)

    def reset(self, num_envs: int) -> None:
        self.values = np.zeros((num_envs, self.size))
        self.counts = np.zeros((num_envs, self.size))
        self.newest = np.full(num_envs, -1, dtype=np.int64)

    def clear(self, rows: np.ndarray) -> None:
        self.values[rows], self.counts[rows], self.newest[rows] = 0.0, 0.0, -1

    def add(self, rows: np.ndarray, scans: np.ndarray, position: np.ndarray) -> None:
        """Scans (R, P) of rows `rows`, taken with the front axle at ξ = position (R,) [m]."""
        first = np.ceil((position + self.distances[0]) / self.cell).astype(np.int64)
        cells = first[:, None] + np.arange(self.span)  # absolute cell indices inside the scan
        spacing = self.distances[1] - self.distances[0]
        at = (cells * self.cell - position[:, None] - self.distances[0]) / spacing
        left = np.clip(np.floor(at).astype(np.int64), 0, self.distances.size - 2)
        frac = at - left
        taken = np.take_along_axis(scans, left, 1) * (1 - frac) + np.take_along_axis(scans, left + 1, 1) * frac
        slot = cells % self.size
        old = self.values[rows[:, None], slot]
        known = (cells <= self.newest[rows, None]) & (self.counts[rows[:, None], slot] > 0)
        level = np.sum(known * (old - taken), axis=1) / np.maximum(known.sum(axis=1), 1)
        taken += level[:, None]
        counts = np.where(known, self.counts[rows[:, None], slot], 0.0)
        blend = 1.0 / np.minimum(counts + 1.0, self.average)
        self.values[rows[:, None], slot] = np.where(known, old + (taken - old) * blend, taken)
        self.counts[rows[:, None], slot] = counts + 1.0
        self.newest[rows] = np.maximum(self.newest[rows], cells[:, -1])

    def height(self, at: np.ndarray) -> np.ndarray:
        """Road heights (N, J) at travel positions `at` [m] (linear between cells; beyond the newest
        scan the newest cell's height)."""
        index = np.minimum(at / self.cell, self.newest[:, None].astype(float))
        left = np.floor(index).astype(np.int64)
        frac = index - left
        rows = np.arange(at.shape[0])[:, None]
        return self.values[rows, left % self.size] * (1 - frac) + self.values[rows, (left + 1) % self.size] * frac


class ValveReplica:
    """The controller's copy of the valve (`valve_response` on its own commands): the damping it
    produces over the coming control step, from the public valve map, lag and hysteresis."""

    def __init__(self, env: Any):
        self.valve = env.tractor.valve
        self.substeps = env.config["simulation_frequency"] // env.config["policy_frequency"]
        self.sub_dt = env.dt / self.substeps
        self.passive = float(current_for_damping(np.array(env.tractor.params.passive_damping), self.valve))
        self.state = ValveState.zeros(0)
        self.mean = np.zeros(0)
        self.last = np.zeros(0)

    def reset(self, num_envs: int) -> None:
        self.state = ValveState.zeros(num_envs)
        self.clear(np.arange(num_envs))

    def clear(self, rows: np.ndarray) -> None:
        self.state.lagged[rows] = self.passive
        self.state.effective[rows] = self.passive
        self.mean = np.resize(self.mean, self.state.lagged.shape)
        self.last = np.resize(self.last, self.state.lagged.shape)
        self.mean[rows] = self.last[rows] = damping_from_current(np.array(self.passive), self.valve)

    def command(self, current: np.ndarray) -> None:
        damping = valve_response(self.state, current, self.valve, self.sub_dt, self.substeps)
        self.mean, self.last = damping.mean(axis=1), damping[:, -1]


class LQPreview(_DampingController):
    """Clipped-optimal LQ preview damping (module docstring: Tomizuka-1976, Hać-1992,
    Tseng–Hedrick-1994).

    Keywords: `weights` (LQWeights: body acceleration 1, tyre force 1, stroke 0.1, effort 0),
    `preview_time` [s] of the register ahead (1 s, capped at the scan's reach), `speed_step_kmh`
    (design speed grid over a speed range, 1 km/h), `noise` (ObserverNoise), `map_cell` [m] (0.05)
    and `map_average` (scans averaged per map cell, 16); `use_preview=False` drops the feed-forward
    (the same LQ's state feedback alone, for ablations)."""

    name = "lq_preview"

    def __init__(
        self,
        env: Any,
        weights: LQWeights = LQWeights(),
        preview_time: float = 1.0,
        speed_step_kmh: float = 1.0,
        noise: ObserverNoise = ObserverNoise(),
        map_cell: float = 0.05,
        map_average: int = 16,
        use_preview: bool = True,
    ):
        super().__init__(env)
        params = env.tractor.params
        self.params = params
        self.model = halfcar_model(params)
        distances = env.tractor.preview_distances
        low, high = env.config["speed_kmh"]
        count = max(int(np.ceil((high - low) / speed_step_kmh)) + 1, 1)
        self.design_speeds = np.linspace(low, high, count) / 3.6
        reach = distances[-1] - self.design_speeds * env.tractor.scan_period
        self.designs = [
            design_preview(self.model, params, v, env.dt, max(min(preview_time * v, r), v * env.dt), weights)
            for v, r in zip(self.design_speeds, reach)
        ]
        width = max(d.positions.size for d in self.designs)
        # Gains and positions padded to one width (zero gain on the padding).
        self.positions = np.zeros((count, width))
        self.preview_gain = np.zeros((count, width))
        for i, d in enumerate(self.designs):
            self.positions[i, : d.positions.size] = d.positions
            self.preview_gain[i, : d.positions.size] = d.preview_gain
        self.state_gain = np.array([d.state_gain for d in self.designs])
        if not use_preview:  # the ablation: the same LQ's feedback alone (no feed-forward)
            self.preview_gain[:] = 0.0
        self.observer = self._observer(noise)
        self.road = RoadMap(distances, params.wheelbase + distances[-1] + 4.0, map_cell, map_average)
        self.replica = ValveReplica(env)
        self.parts += [self.observer, self.road, self.replica]
        self.previous_inputs = np.zeros((0, 1 + ROAD_INPUTS))

    def _observer(self, noise: ObserverNoise) -> KalmanObserver:
        """Steady-state Kalman filter on the model at the control period: inputs [F, ρ] (the
        step's mean road), measurements (deflection, rate, pitch rate, body and axle accelerations)."""
        model, dt = self.model, self.dt
        phi, gamma = zero_order_hold(model.system, np.hstack([model.force, model.road]), dt)
        keys = ("deflection", "deflection_rate", "pitch_rate", "body_accel", "axle_accel")
        rows = np.array([model.outputs[k] for k in keys])
        output, feedthrough = rows[:, :6], rows[:, 6:]
        inputs_noise = np.diag([noise.force, noise.road, noise.road_rate, noise.road, noise.road_rate]) ** 2
        process = gamma @ inputs_noise @ gamma.T + 1e-12 * np.eye(6)
        measurement = (
            np.diag([noise.deflection, noise.deflection_rate, noise.pitch_rate, noise.body_accel, noise.axle_accel])
            ** 2
        )
        gain = kalman_gain(phi, output, process, measurement)
        return KalmanObserver(phi, gamma, output, feedthrough, gain)

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        super().reset(num_envs, seed)
        self.previous_inputs = np.zeros((num_envs, 1 + ROAD_INPUTS))

    def episode_done(self, done: np.ndarray) -> None:
        super().episode_done(done)
        self.previous_inputs[done] = 0.0

    def _road_inputs(self, travel: np.ndarray, speed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ρ̄ of the coming step, ρ at this instant) from the map: front and rear heights and rates."""
        step = speed * self.dt
        wheelbase = self.params.wheelbase
        offsets = np.stack([np.zeros_like(step), step, np.full_like(step, -wheelbase), step - wheelbase], 1)
        at = travel[:, None] + offsets
        h = self.road.height(at)
        front_rate, rear_rate = (h[:, 1] - h[:, 0]) / self.dt, (h[:, 3] - h[:, 2]) / self.dt
        mean = np.stack([0.5 * (h[:, 0] + h[:, 1]), front_rate, 0.5 * (h[:, 2] + h[:, 3]), rear_rate], 1)
        now = np.stack([h[:, 0], front_rate, h[:, 2], rear_rate], 1)
        return mean, now

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        signals = self.observation.decode(obs)
        age, speed, rate = signals["scan_age"], signals["speed"], signals["deflection_rate"]
        new_scan = age < self.last_age + 0.5 * self.dt  # a fresh scan's age did not grow by dt
        self.last_age = age
        travel = self.time * speed
        rows = np.flatnonzero(new_scan)
        if rows.size:
            self.road.add(rows, signals["scan"][rows], (self.time[rows] - age[rows]) * speed[rows])
        step_road, road_now = self._road_inputs(travel, speed)
        measurement = np.stack(
            [signals["deflection"], rate, signals["pitch_rate"], signals["body_accel"], signals["axle_accel"]], 1
        )
        measured_inputs = np.hstack([(self.replica.last * rate)[:, None], road_now])
        state = self.observer.update(self.previous_inputs, measurement, measured_inputs)
        design = np.argmin(np.abs(speed[:, None] - self.design_speeds[None, :]), axis=1)
        register = self.road.height(
            travel[:, None] + self.positions[design] * (speed / self.design_speeds[design])[:, None]
        )
        force = -np.sum(self.state_gain[design] * state, axis=1) - np.sum(self.preview_gain[design] * register, axis=1)
        damping = semi_active_damping(force, rate, self.valve)  # Tseng–Hedrick-1994's clipped optimal
        command = command_for_damping(damping, self.valve)
        self.replica.command(0.5 * (command + 1.0) * self.valve.current_max)
        self.previous_inputs = np.hstack([(self.replica.mean * rate)[:, None], step_road])
        self.time += self.dt
        return command[:, None]
