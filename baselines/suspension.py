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
"""

from __future__ import annotations

from typing import Any

import numpy as np

from envs.core.control.filters import LeakyIntegrator
from envs.core.plants.halfcar import command_for_damping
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


class Skyhook(_DampingController):
    """Semi-active skyhook (Karnopp): c_sky [N s/m], the leaky integrator's time constant [s]."""

    name = "skyhook"

    def __init__(self, env: Any, sky_damping: float = 2.0e4, integrator_time: float = 2.0):
        super().__init__(env)
        self.sky_damping = sky_damping
        self.body_velocity = LeakyIntegrator(env.dt, integrator_time)
        self.parts.append(self.body_velocity)

    def damping(self, signals: dict[str, np.ndarray], new_scan: np.ndarray) -> np.ndarray:
        velocity = self.body_velocity.update(signals["body_accel"])
        rate = signals["deflection_rate"]
        wanted = -self.sky_damping * velocity  # body force the skyhook asks for
        feasible = wanted * rate > 0
        damping = np.where(feasible, wanted / np.where(feasible, rate, 1.0), 0.0)
        return np.clip(damping, self.valve.damping_min, self.valve.damping_max)
