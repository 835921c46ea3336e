"""Driving force observer and friction-estimation run (docs/design.md#friction-estimation,
Fuse-thesis §3.1.3, §3.2)."""

import math

import numpy as np
import pytest

from envs.core import rng
from envs.core.constants import GRAVITY
from envs.core.control.friction_estimation import (
    EstimationSettings,
    dfo_update,
    estimate_friction_map,
    estimated_normal_loads,
)
from envs.core.roads.surfaces import map_mu_max, road_from_segments
from envs.core.vehicles import longitudinal as lon
from envs.core.vehicles.presets import FPEV2_KANON

J, R, CUTOFF, DT = 1.24, 0.302, 100.0, 0.0001


def run_dfo(force, torque):
    """A free wheel J ω̇ = T − r F under given force/torque sequences; returns F̂ per sample."""
    omega = 10.0
    q, out = np.array([J * CUTOFF / R * omega]), []  # observer started at rest: F̂(0) = 0
    for f, t in zip(force, torque):
        omega += DT * (t - R * f) / J
        estimate, q = dfo_update(q, np.array([t]), np.array([omega]), np.array([J]), R, CUTOFF, DT)
        out.append(estimate[0])
    return np.array(out)


def test_dfo_tracks_a_constant_force_without_differentiating_speed():
    time = np.arange(20000) * DT
    torque = 300.0 + 200.0 * np.sin(2 * np.pi * 3.0 * time)  # the wheel speed varies all the time
    estimate = run_dfo(np.full(time.size, 800.0), torque)
    assert abs(estimate[-1] - 800.0) < 0.01 * 800.0
    # First-order response with ω_c = 100 rad/s: 63 % of a step after 1/ω_c = 10 ms.
    assert estimate[int(0.010 / DT)] == pytest.approx(800.0 * (1 - math.exp(-1)), rel=0.03)


def test_dfo_is_a_first_order_low_pass_at_cutoff():
    time = np.arange(5000) * DT
    force = 100.0 * np.sin(CUTOFF * time)  # excitation at ω_c: gain 1/√2, phase −45°
    estimate = run_dfo(force, np.zeros(time.size))[2500:]
    assert np.max(estimate) == pytest.approx(100.0 / math.sqrt(2.0), rel=0.02)


def test_estimated_loads_are_the_load_transfer_equations():
    v = lon.VehicleArrays.from_params(FPEV2_KANON)
    static = estimated_normal_loads(np.zeros(1), np.zeros(1), v)[0]
    np.testing.assert_allclose(static, v.load_static)
    accel = estimated_normal_loads(np.array([2.0]), np.array([5.0]), v)[0]
    assert accel[1] > static[1] and accel[0] < static[0]  # load moves to the rear when accelerating
    assert 2 * accel.sum() == pytest.approx(FPEV2_KANON.mass * GRAVITY)


def tab4_road(n=1):
    # Tab. 4: 30 m, μmax 0.2 on 15–25 m, 0.5 elsewhere.
    return road_from_segments(np.tile([[[15.0, 25.0, 0.2]]], (n, 1, 1)), np.full(n, 0.5), 0.16)


def test_tab4_estimates_within_0_05_away_from_the_patch_edges():
    """docs/design.md#reference-numbers: estimates within ±0.05 of 0.2 / 0.5 one ΔX = 3 m away from each edge."""
    settings = EstimationSettings()
    assert settings.resolution == pytest.approx(3.0)  # ΔX = V_ref / K2 (eq. 3-8)
    estimate, _ = estimate_friction_map(tab4_road(), FPEV2_KANON, 30.0, settings, record=True)
    x = np.linspace(0.0, 30.0, 601)
    mu_hat = map_mu_max(estimate.segments, estimate.mu_default, x[None, :])[0]
    truth = np.where((x >= 15.0) & (x < 25.0), 0.2, 0.5)
    away = (np.abs(x - 15.0) >= 3.0) & (np.abs(x - 25.0) >= 3.0)
    assert np.max(np.abs(mu_hat - truth)[away]) <= 0.05
    # The reference profile of Tab. 4: 1 m/s² ramp to 3 m/s (reached at t1 = 3 s), then held.
    traces = estimate.traces
    held = traces["time"][:, 0] > 4.0
    assert np.max(np.abs(traces["speed"][held, 0] - 3.0)) < 0.2
    # The sweep passes the tire's peak slip (λp0 = 0.16) each period: that is what finds μmax.
    assert np.max(traces["slip_front"][:, 0]) > 0.16


def test_estimation_is_batched_and_noise_is_reproducible():
    road = road_from_segments(np.array([[[15.0, 25.0, 0.2]], [[0.0, 0.0, 0.2]]]), np.array([0.5, 0.3]), 0.16)
    streams = rng.seed_states(np.array([7, 8]))
    first, _ = estimate_friction_map(
        road, FPEV2_KANON, 30.0, speed_noise_std=0.02, accel_noise_std=0.1, streams=streams.copy()
    )
    again, _ = estimate_friction_map(
        road, FPEV2_KANON, 30.0, speed_noise_std=0.02, accel_noise_std=0.1, streams=streams.copy()
    )
    np.testing.assert_array_equal(first.segments, again.segments)
    assert np.all(np.isfinite(first.segments))
    uniform = map_mu_max(first.segments[1:], first.mu_default[1:], np.linspace(3, 30, 50)[None, :])
    assert np.max(np.abs(uniform - 0.3)) < 0.1  # noisy sensors: the map is still close
    with pytest.raises(ValueError, match="streams"):
        estimate_friction_map(road, FPEV2_KANON, 30.0, speed_noise_std=0.02)


def test_settings_are_validated():
    with pytest.raises(ValueError, match="within"):
        EstimationSettings(amplitude=0.5, offset=0.5)
    with pytest.raises(ValueError, match="frequency"):
        EstimationSettings(frequency=0.0)


def test_tool_prints_the_tab4_map(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    plot = tmp_path / "estimation.png"
    done = subprocess.run(
        [sys.executable, "tools/estimate_friction.py", "--plot", str(plot)],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    worst = float(done.stdout.split("away from the patch edges:")[1].split()[0])
    assert worst <= 0.05 and plot.stat().st_size > 10_000
