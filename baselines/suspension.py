"""Semi-active front-axle controllers for PreviewSuspension-v0 (Lee-thesis, docs/design.md#baselines).

Every controller decides a damping coefficient c [N s/m] per step and asks the valve for it
through the inverse valve map (`command_for_damping`); the valve's lag and hysteresis are
the plant's. They read the observation by name in physical units (`env.observation_layout.decode`)
and the tractor's public data (`env.tractor`: valve map, preview distances, LiDAR period).

- `passive`: c = 1.5e4 N s/m, the passive reference (Table 10's "passive").
- `roughness` (thesis): the road-roughness index R from the LiDAR scans (RANSAC line, RMS of
  the residuals, accumulated along travel; `envs.core.roads.sensing`) schedules c through a
  piecewise-linear table.
- `bump_preview` (thesis): the bump detector finds a bump's crest at distance d ahead; the
  axle reaches it after t = d/V, and the damper is softened from a lead time before the bump
  until a hold time after it, then restored to the base damping.
- `preview_semi_active` (thesis): both, the roughness schedule as the base damping.
- `skyhook` (Karnopp 1974, classic): the wanted body force −c_sky v_b, clipped to what a
  damper can give: c = −c_sky v_b / ṡ when that is ≥ 0, else c_min; v_b, the body's vertical
  velocity above the front axle, from a leaky integral of the body accelerometer.
- `sh_add` (Savaresi-Spelta 2007): the two-state mixed sky-hook / acceleration-driven damper,
  sky-hook's switch where the body motion is slow (ẍ² ≤ α² ẋ²), ADD's where it is fast.
- `groundhook` (Valášek et al. 1997) and `hybrid` (Goncalves-Ahmadian 2003): the road-holding
  side, the ground-hook force −c_gnd v_a on the axle, and a weighted mix of the sky-hook and
  ground-hook forces; v_a, the axle's vertical velocity, is v_b + ṡ (kinematics of the stroke).

Signs: ṡ is the stroke (deflection) rate, compression positive, ṡ = v_a − v_b; the damper
pushes the body up with c ṡ and the axle down with the same force. The papers write the
relative velocity body minus wheel, ẋ − ẋ_t = −ṡ.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from envs.core.control.filters import LeakyIntegrator
from envs.core.plants.halfcar import command_for_damping, damping_for_force
from envs.core.roads.sensing import ROUGHNESS_LENGTH, BumpDetector, RoughnessIndex


class _DampingController:
    """Env-facing base: decodes the observation, tracks new LiDAR scans, returns the valve
    command for the damping `damping(signals, new_scan)` decides. Stateful helpers listed in
    `parts` (each with reset(num_envs) and clear(rows)) are reset with the controller."""

    name = ""
    privileged = False

    def __init__(self, env: Any):
        self.tractor = env.tractor
        self.valve = env.tractor.valve
        self.dt = env.dt
        self.observation = env.observation_layout
        self.time = np.zeros(0)
        self.last_age = np.zeros(0)
        self.parts: list[Any] = []

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.time = np.zeros(num_envs)
        self.last_age = np.full(num_envs, np.inf)
        for part in self.parts:
            part.reset(num_envs)

    def episode_done(self, done: np.ndarray) -> None:
        self.time[done] = 0.0
        self.last_age[done] = np.inf
        for part in self.parts:
            part.clear(done)

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        signals = self.observation.decode(obs)
        age = signals["scan_age"]
        new_scan = age < self.last_age + 0.5 * self.dt  # a fresh scan's age did not grow by dt
        self.last_age = age
        damping = self.damping(signals, new_scan)
        self.time += self.dt
        return command_for_damping(damping, self.valve)[:, None]

    def damping(self, signals: dict[str, np.ndarray], new_scan: np.ndarray) -> np.ndarray:
        raise NotImplementedError


class Passive(_DampingController):
    """Fixed damping (default: the tractor's passive 1.5e4 N s/m)."""

    name = "passive"

    def __init__(self, env: Any, damping: float | None = None):
        super().__init__(env)
        self.value = env.tractor.params.passive_damping if damping is None else damping

    def damping(self, signals: dict[str, np.ndarray], new_scan: np.ndarray) -> np.ndarray:
        return np.full(signals["speed"].shape, self.value)


#: Roughness schedule: roughness index levels [m] → damping [N s/m], interpolated linearly
#: and held beyond the ends [assumed: the thesis' table is not given; tuned with
#: tools/tune_damping.py, docs/calibration.md].
ROUGHNESS_LEVELS = (0.001, 0.003, 0.006)
ROUGHNESS_DAMPING = (2.4e4, 2.1e4, 1.8e4)


class RoughnessSchedule:
    """Batched roughness index and its damping schedule (shared by two controllers)."""

    def __init__(
        self,
        distances: np.ndarray,
        levels: tuple[float, ...],
        damping: tuple[float, ...],
        length: float,
        noise_std: float,
    ):
        if len(levels) != len(damping) or any(b <= a for a, b in zip(levels, levels[1:])):
            raise ValueError(
                f"roughness schedule is invalid: levels {levels} must increase and match damping {damping}"
            )
        self.roughness = RoughnessIndex(distances, length, noise_std)
        self.levels, self.damping_levels = np.asarray(levels), np.asarray(damping)
        self.last_scan_time = np.zeros(0)

    def reset(self, num_envs: int) -> None:
        self.roughness.reset(num_envs)
        self.last_scan_time = np.zeros(num_envs)

    def clear(self, rows: np.ndarray) -> None:
        self.roughness.clear(rows)
        self.last_scan_time[rows] = 0.0

    def update(self, scan: np.ndarray, speed: np.ndarray, new_scan: np.ndarray, scan_time: np.ndarray) -> None:
        """New scans of rows `new_scan` taken at `scan_time` [s]: the distance travelled is
        V times the time since each row's previous scan (one or more LiDAR periods)."""
        rows = np.flatnonzero(new_scan)
        if rows.size:
            travel = speed[rows] * (scan_time[rows] - self.last_scan_time[rows])
            self.roughness.update(rows, scan[rows], travel)
            self.last_scan_time[rows] = scan_time[rows]

    @property
    def index(self) -> np.ndarray:
        return self.roughness.index

    def damping(self) -> np.ndarray:
        index = np.nan_to_num(self.index, nan=self.levels[0])
        return np.interp(index, self.levels, self.damping_levels)


def roughness_schedule(
    env: Any, levels: tuple[float, ...], damping: tuple[float, ...], length: float
) -> RoughnessSchedule:
    """The roughness schedule on the env's LiDAR scan points and noise."""
    return RoughnessSchedule(env.tractor.preview_distances, levels, damping, length, env.config["lidar_noise"])


class Roughness(_DampingController):
    """Damping scheduled on the LiDAR road-roughness index (thesis). `length`: the distance
    [m] over which scans are accumulated (forgetting length) [assumed 5 m]."""

    name = "roughness"

    def __init__(
        self,
        env: Any,
        levels: tuple[float, ...] = ROUGHNESS_LEVELS,
        damping: tuple[float, ...] = ROUGHNESS_DAMPING,
        length: float = ROUGHNESS_LENGTH,
    ):
        super().__init__(env)
        self.schedule = roughness_schedule(env, levels, damping, length)
        self.parts.append(self.schedule)

    def damping(self, signals: dict[str, np.ndarray], new_scan: np.ndarray) -> np.ndarray:
        self.schedule.update(signals["scan"], signals["speed"], new_scan, self.time - signals["scan_age"])
        return self.schedule.damping()

    def episode_metrics(self, done: np.ndarray) -> dict[str, np.ndarray]:
        """The roughness index at the episode's end [m]."""
        return {"roughness_index": self.schedule.index.copy()}


class BumpTimer:
    """Batched soften-ahead-of-the-bump timing: from a detection at distance d the crest
    arrives after d/V; soft from (crest − half_length − lead·V) to (crest + half_length + hold·V)."""

    def __init__(self, detector: BumpDetector, half_length: float, lead: float, hold: float):
        self.detector, self.half_length, self.lead, self.hold = detector, half_length, lead, hold
        self.soft_from = np.zeros(0)
        self.soft_until = np.zeros(0)

    def reset(self, num_envs: int) -> None:
        self.soft_from = np.full(num_envs, np.inf)
        self.soft_until = np.full(num_envs, -np.inf)

    def clear(self, rows: np.ndarray) -> None:
        self.soft_from[rows], self.soft_until[rows] = np.inf, -np.inf

    def update(
        self, distances: np.ndarray, signals: dict[str, np.ndarray], new_scan: np.ndarray, now: np.ndarray
    ) -> None:
        rows = np.flatnonzero(new_scan)
        if rows.size == 0:
            return
        seen, crest = self.detector.detect(distances, signals["scan"][rows])
        speed = np.maximum(signals["speed"][rows], 0.1)
        scan_time = now[rows] - signals["scan_age"][rows]
        start = scan_time + (crest - self.half_length) / speed - self.lead
        end = scan_time + (crest + self.half_length) / speed + self.hold
        # A detection refines the pending bump, or opens the next one once it has passed.
        pending = self.soft_until[rows] >= now[rows]
        take = seen & (~pending | (start <= self.soft_until[rows]))
        self.soft_from[rows] = np.where(take, start, self.soft_from[rows])
        self.soft_until[rows] = np.where(take, end, self.soft_until[rows])

    def soft(self, now: np.ndarray) -> np.ndarray:
        return (now >= self.soft_from) & (now <= self.soft_until)


class BumpPreview(_DampingController):
    """Soften (c_soft, default c_min) ahead of each detected bump, restore the base damping
    (passive) after it (thesis). The soft window spans half_length [m] either side of the
    crest, opened `lead` [s] early for the valve's lag and held `hold` [s] after [assumed,
    tuned on the `bumps` scenario]. Softening only isolates when the bump's input is above
    the body modes: the controller softens only when V / bump_length > soft_above_hz
    (3 Hz ≈ √2 × the 2.1 Hz pitch mode; below it, slow bumps excite the body modes and
    softening raises the body acceleration: docs/results.md)."""

    name = "bump_preview"

    def __init__(
        self,
        env: Any,
        soft_damping: float | None = None,
        half_length: float = 0.1,
        lead: float = 0.05,
        hold: float = 0.0,
        bump_length: float = 0.6,
        soft_above_hz: float = 3.0,
        detector: BumpDetector = BumpDetector(),
    ):
        super().__init__(env)
        self.soft_damping = env.tractor.valve.damping_min if soft_damping is None else soft_damping
        self.timer = BumpTimer(detector, half_length, lead, hold)
        self.parts.append(self.timer)
        self.base = env.tractor.params.passive_damping
        self.soft_speed = soft_above_hz * bump_length

    def base_damping(self, signals: dict[str, np.ndarray], new_scan: np.ndarray) -> np.ndarray:
        return np.full(signals["speed"].shape, self.base)

    def damping(self, signals: dict[str, np.ndarray], new_scan: np.ndarray) -> np.ndarray:
        base = self.base_damping(signals, new_scan)
        self.timer.update(self.tractor.preview_distances, signals, new_scan, self.time)
        soft = self.timer.soft(self.time) & (signals["speed"] > self.soft_speed)
        return np.where(soft, self.soft_damping, base)


class PreviewSemiActive(BumpPreview):
    """The thesis' combination: the roughness schedule as the base damping, softened ahead of
    detected bumps."""

    name = "preview_semi_active"

    def __init__(
        self,
        env: Any,
        levels: tuple[float, ...] = ROUGHNESS_LEVELS,
        damping: tuple[float, ...] = ROUGHNESS_DAMPING,
        length: float = ROUGHNESS_LENGTH,
        **bump: Any,
    ):
        super().__init__(env, **bump)
        self.schedule = roughness_schedule(env, levels, damping, length)
        self.parts.append(self.schedule)

    def base_damping(self, signals: dict[str, np.ndarray], new_scan: np.ndarray) -> np.ndarray:
        self.schedule.update(signals["scan"], signals["speed"], new_scan, self.time - signals["scan_age"])
        return self.schedule.damping()


def hook_damping(
    body_velocity: np.ndarray,
    axle_velocity: np.ndarray,
    rate: np.ndarray,
    gain: float,
    sky_weight: float,
    valve: Any,
) -> np.ndarray:
    """The hybrid sky-hook / ground-hook damping, clipped to the valve's range (Goncalves-Ahmadian
    2003, the hybrid policy: F = G [α σ_sky + (1 − α) σ_gnd], σ_sky = ẋ if ẋ (ẋ − ẋ_t) ≥ 0 else 0,
    σ_gnd = −ẋ_t if −ẋ_t (ẋ − ẋ_t) ≥ 0 else 0, c = F / (ẋ − ẋ_t)). With ẋ − ẋ_t = −ṡ each
    hook's damping is its wanted force over the stroke rate where the damper can give it, else
    0: c_sky = max(−v_b/ṡ, 0) (Karnopp's sky-hook), c_gnd = max(v_a/ṡ, 0) (ground-hook).
    sky_weight α = 1 is the sky-hook alone, α = 0 the ground-hook alone."""
    sky = damping_for_force(-body_velocity, rate)
    ground = damping_for_force(axle_velocity, rate)
    damping = gain * (sky_weight * sky + (1.0 - sky_weight) * ground)
    return np.clip(damping, valve.damping_min, valve.damping_max)


class _BodyVelocityController(_DampingController):
    """Base of the feedback laws: v_b, the body's vertical velocity above the front axle, from
    a leaky integral (time constant `integrator_time` [s]) of the body accelerometer."""

    def __init__(self, env: Any, integrator_time: float):
        super().__init__(env)
        self.body_velocity = LeakyIntegrator(env.dt, integrator_time)
        self.parts.append(self.body_velocity)


class Skyhook(_BodyVelocityController):
    """Semi-active skyhook (Karnopp): c_sky [N s/m], the leaky integrator's time constant [s]."""

    name = "skyhook"

    def __init__(self, env: Any, sky_damping: float = 2.0e4, integrator_time: float = 2.0):
        super().__init__(env, integrator_time)
        self.sky_damping = sky_damping

    def damping(self, signals: dict[str, np.ndarray], new_scan: np.ndarray) -> np.ndarray:
        velocity = self.body_velocity.update(signals["body_accel"])
        rate = signals["deflection_rate"]
        return hook_damping(velocity, velocity + rate, rate, self.sky_damping, 1.0, self.valve)


#: SH-ADD's frequency limit α [rad/s] between its sky-hook and ADD branches: where the two-state
#: sky-hook's and ADD's RMS body accelerations cross on this tractor, 1.57 Hz, just above its
#: 1.41 Hz bounce mode (5 mm sinusoidal roads at 20 km/h, 0.05 Hz steps: sky-hook better below,
#: ADD above; measured with the defaults of PreviewSuspension-v0).
SH_ADD_CROSSOVER = 2.0 * np.pi * 1.57


def sh_add_high(body_accel: np.ndarray, body_velocity: np.ndarray, rate: np.ndarray, crossover: float) -> np.ndarray:
    """Where the mixed SH-ADD law (Savaresi-Spelta 2007) asks for c_max. A motion at ω has
    |ẍ| = ω |ẋ|, so ẍ² − α² ẋ² ≤ 0 selects sky-hook's switch below the frequency limit α:
    c_max when ẋ (ẋ − ẋ_t) > 0, i.e. v_b ṡ < 0; above it ADD's (Savaresi et al. 2005): c_max
    when ẍ (ẋ − ẋ_t) > 0, i.e. a_b ṡ < 0. Elsewhere c_min."""
    slow = body_accel**2 - crossover**2 * body_velocity**2 <= 0.0
    return np.where(slow, body_velocity * rate < 0.0, body_accel * rate < 0.0)


class ShAdd(_BodyVelocityController):
    """Mixed sky-hook and acceleration-driven damper, the two-state law of Savaresi-Spelta
    2007 (the SH-ADD algorithm): c = c_max if [ẍ² − α² ẋ² ≤ 0 and ẋ (ẋ − ẋ_t) > 0] or
    [ẍ² − α² ẋ² > 0 and ẍ (ẋ − ẋ_t) > 0], else c_min, with ẍ the body accelerometer above the
    front axle, ẋ its leaky integral (as `skyhook`) and ẋ − ẋ_t = −ṡ the measured stroke rate. `crossover` α
    [rad/s]: the paper puts it where the sky-hook and ADD frequency responses of the body
    acceleration cross (sky-hook better around the body resonance, ADD above it); default
    2π × 1.57 Hz, that crossing measured on this tractor (`SH_ADD_CROSSOVER`). The design
    point is the `default` scenario, 8 km/h; `damping_low` < `damping_high` (default the
    valve's c_min, c_max; ValueError otherwise) are the two states, asked of the valve through its inverse map like
    every controller here (its lag and hysteresis are the plant's)."""

    name = "sh_add"

    def __init__(
        self,
        env: Any,
        crossover: float = SH_ADD_CROSSOVER,
        integrator_time: float = 2.0,
        damping_low: float | None = None,
        damping_high: float | None = None,
    ):
        super().__init__(env, integrator_time)
        self.crossover = crossover
        self.damping_low = self.valve.damping_min if damping_low is None else damping_low
        self.damping_high = self.valve.damping_max if damping_high is None else damping_high
        if not self.damping_low < self.damping_high:
            raise ValueError(
                f"sh_add damping_low={self.damping_low!r} is invalid: expected below damping_high={self.damping_high!r}"
            )

    def damping(self, signals: dict[str, np.ndarray], new_scan: np.ndarray) -> np.ndarray:
        accel = signals["body_accel"]
        velocity = self.body_velocity.update(accel)
        high = sh_add_high(accel, velocity, signals["deflection_rate"], self.crossover)
        return np.where(high, self.damping_high, self.damping_low)


class Hybrid(_BodyVelocityController):
    """Hybrid sky-hook / ground-hook (Goncalves-Ahmadian 2003, the hybrid policy; `hook_damping`):
    c = G [α c_sky + (1 − α) c_gnd] clipped to [c_min, c_max], the ground-hook part from the
    axle's velocity v_a = v_b + ṡ (the accelerometer's leaky integral plus the measured stroke
    rate: no second integrator, and no axle sensor beyond the stroke's). `gain` G [N s/m],
    `sky_weight` α: default G = 2e4 N s/m (skyhook's c_sky) and α = 0.85 [tuned: the best RMS
    tire force of α ∈ {0.7, 0.8, 0.85, 0.9} × G ∈ {2e4, 2.5e4} on the `default` scenario's seeds
    0–15]. Design point: the `default` scenario, 8 km/h."""

    name = "hybrid"

    def __init__(self, env: Any, gain: float = 2.0e4, sky_weight: float = 0.85, integrator_time: float = 2.0):
        super().__init__(env, integrator_time)
        if not 0.0 <= sky_weight <= 1.0:
            raise ValueError(f"hybrid sky_weight={sky_weight} is invalid: expected within [0, 1]")
        self.gain, self.sky_weight = gain, sky_weight

    def damping(self, signals: dict[str, np.ndarray], new_scan: np.ndarray) -> np.ndarray:
        velocity = self.body_velocity.update(signals["body_accel"])
        rate = signals["deflection_rate"]
        return hook_damping(velocity, velocity + rate, rate, self.gain, self.sky_weight, self.valve)


class Groundhook(Hybrid):
    """Ground-hook (Valášek et al. 1997): the wanted axle force −c_gnd v_a, clipped to what the
    damper can give, c = c_gnd v_a / ṡ when ≥ 0, else c_min (`hook_damping` with α = 0).
    `ground_damping` c_gnd [N s/m], default 2e4 (skyhook's c_sky). Design point: the `default`
    scenario, 8 km/h. On this tractor it loses road holding (≈ −18 % RMS tire force against the
    passive twin, docs/results.md): the front tire's dynamic force is mostly the heavy body's
    bounce and pitch carried through the suspension, not the light axle's hop, and ground-hook,
    blind to the body, leaves those modes at c_min half of the time (at a constant c_min the
    tire force is ≈ 26 % worse than passive); a c_gnd of 5e3 … 1e5 does not change that."""

    name = "groundhook"

    def __init__(self, env: Any, ground_damping: float = 2.0e4, integrator_time: float = 2.0):
        super().__init__(env, ground_damping, 0.0, integrator_time)
