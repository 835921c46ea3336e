"""`lq_preview`: clipped-optimal LQ preview damping on PreviewSuspension-v0 (baselines/lq_preview.py),
and the linear-system tools it is built on (envs/core/control/linear.py)."""

import gymnasium as gym
import numpy as np
import pytest

from agents.evaluation import rollout
from baselines import baseline_names, make_baseline
from baselines.lq_preview import LQPreview, RoadMap
from envs.core.control.linear import kalman_gain, lq_gain, zero_order_hold
from envs.core.plants.halfcar import semi_active_damping
from envs.preview_suspension import SURFACE_NAMES

ENV_ID = "chassis/PreviewSuspension-v0"


def make_env(episodes: int, **kwargs):
    return gym.make_vec(ENV_ID, num_envs=episodes, vectorization_mode="vector_entry_point", **kwargs)


def improvement(controller, episodes: int = 4, seed: int = 100, **kwargs) -> np.ndarray:
    """Per-road RMS body acceleration improvement over the passive twin [%] (the SCORE's metric)."""
    vec = make_env(episodes, **kwargs)
    built = make_baseline(ENV_ID, controller, vec) if isinstance(controller, str) else controller(vec)
    metrics = rollout(vec, built, seed=seed).metrics
    assert np.all(metrics["max_damper_power"] <= 0.0)
    return metrics["improvement_body_accel_pct"]


def test_lq_preview_is_registered_and_not_privileged():
    assert "lq_preview" in baseline_names(ENV_ID)
    assert LQPreview.privileged is False


# ------------------------------------------------------------------ the laws
def test_zero_order_hold_of_a_double_integrator():
    """Φ = [[1, dt], [0, 1]], Γ = [dt²/2, dt] exactly."""
    phi, gamma = zero_order_hold(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]), 0.1)
    np.testing.assert_allclose(phi, [[1.0, 0.1], [0.0, 1.0]], atol=1e-14)
    np.testing.assert_allclose(gamma[:, 0], [0.005, 0.1], atol=1e-14)


def test_lq_gain_solves_the_scalar_riccati_equation():
    """x⁺ = a x + b u, cost q x² + r u²: P = q + a²P − (abP)²/(r + b²P), K = abP/(r + b²P)."""
    a, b, q, r = 1.2, 0.5, 2.0, 0.3
    k = lq_gain(np.array([[a]]), np.array([[b]]), np.array([[q]]), np.array([[r]]), np.zeros((1, 1)))[0, 0]
    # Closed form of the scalar equation's positive root.
    c2, c1, c0 = b * b, r * (1 - a * a) - q * b * b, -q * r
    p = (-c1 + np.sqrt(c1 * c1 - 4 * c2 * c0)) / (2 * c2)
    assert k == pytest.approx(a * b * p / (r + b * b * p), rel=1e-10)
    assert abs(a - b * k) < 1.0


def test_kalman_gain_makes_the_estimation_error_decay():
    """The steady-state gain stabilises the error dynamics (I − L C) A of an unstable system."""
    system = np.array([[1.05, 0.1], [0.0, 0.98]])
    output = np.array([[1.0, 0.0]])
    gain = kalman_gain(system, output, np.diag([1e-4, 1e-2]), np.array([[1e-3]]))
    error = (np.eye(2) - gain @ output) @ system
    assert np.max(np.abs(np.linalg.eigvals(error))) < 1.0


def test_clipped_optimal_law_picks_the_branch():
    """Tseng–Hedrick's clipped optimal: F*/ṡ clipped to [c_min, c_max] where F*·ṡ > 0, else c_min."""
    valve = LQPreview(make_env(1)).valve
    force = np.array([1000.0, 1000.0, -1000.0, 1e5, 1.0, 500.0])
    rate = np.array([0.1, -0.1, -0.1, 0.1, 0.1, 0.0])
    expected = [1e4, valve.damping_min, 1e4, valve.damping_max, valve.damping_min, valve.damping_min]
    np.testing.assert_allclose(semi_active_damping(force, rate, valve), expected)


def test_road_map_levels_scans_taken_at_unknown_heights():
    """Scans relative to the road under the axle at their instants, taken every 0.15 m, give the
    road along the travel relative to the first scan's reference (their offsets levelled away)."""
    distances = np.linspace(0.5, 5.0, 32)
    road = lambda x: 0.02 * np.sin(2 * np.pi * x / 3.0) + 0.01 * x  # noqa: E731  (a slope and a wave)
    road_map = RoadMap(distances, 12.0, 0.05, 16)
    road_map.reset(1)
    for position in np.arange(0.0, 6.0, 0.15):
        scan = road(position + distances) - road(position)
        road_map.add(np.array([0]), scan[None, :], np.array([position]))
    at = np.linspace(1.0, 10.0, 50)[None, :]
    np.testing.assert_allclose(road_map.height(at), road(at) - road(0.0), atol=1e-3)


def test_observer_converges_on_the_linear_model():
    """The Kalman filter, started 1 cm off in every position, tracks the linear half-car driven by
    a known damper force and road: the error has fallen 100-fold after 2 s."""
    controller = LQPreview(make_env(1))
    observer = controller.observer
    generator = np.random.default_rng(0)
    observer.reset(1)
    truth = np.zeros((1, 6))
    observer.state[:] = np.array([0.01, 0.01, 0.01, 0.0, 0.0, 0.0])
    start = np.abs(observer.state - truth).max()
    previous = np.zeros((1, 5))
    for _ in range(100):
        truth = truth @ observer.system.T + previous @ observer.inputs.T
        now = np.concatenate([[500.0], generator.normal(0.0, [5e-3, 0.05, 5e-3, 0.05])])[None, :]
        measurement = truth @ observer.output.T + now @ observer.feedthrough.T
        observer.update(previous, measurement, now)
        previous = now
    assert np.abs(observer.state - truth).max() < start / 100


# ------------------------------------------------------------------ the env properties
@pytest.mark.parametrize("surface", SURFACE_NAMES)
def test_beats_preview_semi_active_on_every_surface(surface):
    """A larger body acceleration improvement than the thesis' `preview_semi_active` on every road (by 3 points
    on the mean) at the default 8 km/h, on the same four 8 s roads per surface."""
    lq = improvement("lq_preview", surface=surface, duration=8.0)
    thesis = improvement("preview_semi_active", surface=surface, duration=8.0)
    assert np.mean(lq) > np.mean(thesis) + 3.0
    assert np.all(lq > thesis)


@pytest.mark.parametrize("speed_kmh", [10.0, 20.0])
def test_beats_preview_semi_active_on_bumps(speed_kmh):
    """The `bumps` scenario (pave) at 10 and 20 km/h, where the thesis' bump softening acts (12 s
    drives: 2 bumps at 10 km/h, 3 at 20 km/h)."""
    lq = improvement("lq_preview", scenario="bumps", speed_kmh=speed_kmh, duration=12.0)
    thesis = improvement("preview_semi_active", scenario="bumps", speed_kmh=speed_kmh, duration=12.0)
    assert np.mean(lq) > np.mean(thesis)


def test_the_preview_feed_forward_helps_on_rough_ground():
    """On pebble the previewed road stands out of the LiDAR noise: the feed-forward adds to the same
    LQ's state feedback (by about 2 points on average; not on every road)."""
    lq = improvement("lq_preview", surface="pebble", duration=10.0)
    feedback = improvement(lambda env: LQPreview(env, use_preview=False), surface="pebble", duration=10.0)
    assert np.mean(lq - feedback) > 1.0
    assert np.sum(lq > feedback) >= 3


def test_speed_range_is_covered_by_a_design_grid():
    """`field` (3–15 km/h): a design per km/h; each row uses the nearest one."""
    vec = make_env(3, scenario="field", duration=2.0)
    controller = LQPreview(vec)
    np.testing.assert_allclose(controller.design_speeds * 3.6, np.arange(3.0, 16.0))
    metrics = rollout(vec, controller, seed=7).metrics
    assert np.all(np.isfinite(metrics["rms_body_accel"])) and np.all(metrics["max_damper_power"] <= 0.0)


def test_autoreset_rows_start_afresh():
    vec = make_env(2, scenario="bumps", speed_kmh=20.0, duration=2.0)
    controller = make_baseline(ENV_ID, "lq_preview", vec)
    first = rollout(vec, controller, seed=3).metrics
    second = rollout(vec, controller, seed=3).metrics
    np.testing.assert_array_equal(first["rms_body_accel"], second["rms_body_accel"])
