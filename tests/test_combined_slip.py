"""Combined-slip tire models and the λ-Method (docs/design.md#combined-slip, Fuse-thesis §2.2.3, §5.1)."""

import numpy as np
import pytest

from envs.core.tires.combined_slip import (
    TIRE_MODELS,
    TireParams,
    best_slip_for_angle,
    best_slip_pair,
    brush_forces,
    coasting_direction,
    combined_slip_magnitude,
    lambda_method_forces,
    lambda_method_slip_for_angle,
    magic_formula_forces,
    optimal_slip_pair,
    tire_forces,
    workload,
)
from envs.core.tires.curves import magic_formula, magic_formula_stiffness

THETA_DEG = np.array([0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0])
THETA = np.deg2rad(THETA_DEG)
#: Reference values (docs/design.md#reference-numbers), λp0 = 0.16.
ALPHA_REF = [0.0, 0.09260, 0.14949, 0.16069, 0.13901, 0.08009, 0.0]
SLIP_REF = [0.16, 0.13486, 0.06962, -0.01288, -0.08965, -0.14177, -0.16]
#: Brush model (φ = 0.8, K_b = 1/λp0): the λ-Method pairs' direction errors at 30…150°
#: (docs/design.md#reference-numbers: 4.5, 1.8, 5.7, 8.7, 5.6 ± 0.3°, recomputed to two decimals by an independent
#: implementation; the force falls short of θ at 30° and 60°, beyond it at 90…150°).
BRUSH_ERRORS_DEG = [-4.52, -1.84, 5.67, 8.69, 5.63]


def tire(n, mu=1.0, lambda_p0=0.16, phi=0.8):
    return TireParams(np.full(n, mu), np.full(n, lambda_p0), np.full(n, phi))


def direction_deg(fx, fy):
    return np.rad2deg(np.arctan2(fy, fx))


def test_optimal_pairs_reproduce_the_reference_values():
    slip, alpha = optimal_slip_pair(THETA, 0.16)
    np.testing.assert_allclose(alpha, ALPHA_REF, atol=1e-4)
    np.testing.assert_allclose(slip, SLIP_REF, atol=1e-4)
    assert np.rad2deg(coasting_direction(0.16)) == pytest.approx(85.41, abs=0.005)
    # Coasting point: λ = 0 at θ = acos(λp0/2), α = acos(1 − λp0²/2) (eq. 5-5).
    slip_c, alpha_c = optimal_slip_pair(coasting_direction(0.16), 0.16)
    assert abs(slip_c) < 1e-12 and alpha_c == pytest.approx(np.arccos(1 - 0.16**2 / 2), abs=1e-12)
    # A negative θ mirrors the slip angle.
    slip_m, alpha_m = optimal_slip_pair(-THETA, 0.16)
    np.testing.assert_allclose(slip_m, slip)
    np.testing.assert_allclose(alpha_m, -alpha)


def test_lambda_method_model_puts_the_optimal_pair_on_the_limit_in_the_wanted_direction():
    slip, alpha = optimal_slip_pair(THETA, 0.16)
    np.testing.assert_allclose(combined_slip_magnitude(slip, alpha), 0.16, atol=1e-12)
    fx, fy = lambda_method_forces(slip, alpha, tire(7))
    np.testing.assert_allclose(workload(fx, fy, 1.0), 1.0, atol=1e-12)
    np.testing.assert_allclose(direction_deg(fx, fy), THETA_DEG, atol=1e-9)


def test_lambda_method_model_pure_slip_is_the_magic_formula_and_the_force_is_along_the_slip_velocity():
    lam = np.linspace(-0.9, 0.9, 37)
    fx, fy = lambda_method_forces(lam, np.zeros_like(lam), tire(37, mu=0.7))
    mu, _ = magic_formula(np.abs(lam), 0.7, magic_formula_stiffness(0.16), 1.65, 0.0)
    np.testing.assert_allclose(fx, np.sign(lam) * mu, atol=1e-12)
    np.testing.assert_allclose(fy, 0.0, atol=1e-15)
    # Combined slip: the force is parallel to V_w − V, V_w along the heading, V at −α from it.
    rng = np.random.default_rng(1)
    wheel, speed, alpha = rng.uniform(5, 15, 50), rng.uniform(5, 15, 50), rng.uniform(-0.3, 0.3, 50)
    slip = (wheel - speed) / np.maximum(wheel, speed)
    fx, fy = lambda_method_forces(slip, alpha, tire(50))
    slip_velocity = np.stack([wheel - speed * np.cos(alpha), speed * np.sin(alpha)], axis=1)
    cross = fx * slip_velocity[:, 1] - fy * slip_velocity[:, 0]
    np.testing.assert_allclose(cross, 0.0, atol=1e-10)
    assert np.all(fx * slip_velocity[:, 0] + fy * slip_velocity[:, 1] > 0)


def test_brush_model_saturation_and_the_reference_direction_errors():
    # Pure traction saturates at λp0 (K_b = 1/λp0), pure braking at λp0/(1 + λp0) ≈ 0.138.
    fx, _ = brush_forces(np.array([0.08, 0.16, 0.3]), np.zeros(3), tire(3))
    np.testing.assert_allclose(fx, [3 * 0.5 - 3 * 0.25 + 0.125, 1.0, 1.0])
    fx_b, _ = brush_forces(np.array([-0.16 / 1.16]), np.zeros(1), tire(1))
    assert fx_b[0] == pytest.approx(-1.0)
    slip, alpha = optimal_slip_pair(THETA, 0.16)
    fx, fy = brush_forces(slip, alpha, tire(7))
    assert np.all(workload(fx, fy, 1.0) >= 0.99)
    errors = direction_deg(fx, fy) - THETA_DEG
    np.testing.assert_allclose(errors[1:6], BRUSH_ERRORS_DEG, atol=0.01)


def test_brush_models_own_optimum_for_pure_braking_is_below_lambda_p0():
    slip, alpha, value = best_slip_pair("brush", np.array([np.pi]), tire(1), 0.35)
    assert value[0] == pytest.approx(1.0, abs=1e-6)
    assert slip[0] == pytest.approx(-0.138, abs=2e-3) and alpha[0] == pytest.approx(0.0, abs=1e-6)


def test_combined_magic_formula_reduces_to_the_pure_curves_and_stays_on_the_friction_circle():
    lam = np.linspace(-0.8, 0.8, 33)
    fx, fy = magic_formula_forces(lam, np.zeros_like(lam), tire(33, mu=0.9))
    mu, _ = magic_formula(lam, 0.9, magic_formula_stiffness(0.16), 1.65, 0.0)
    np.testing.assert_allclose(fx, mu, atol=1e-12)
    np.testing.assert_allclose(fy, 0.0, atol=1e-15)
    alpha = np.linspace(-0.35, 0.35, 29)
    fx, fy = magic_formula_forces(np.zeros_like(alpha), alpha, tire(29, mu=0.9, phi=0.8))
    np.testing.assert_allclose(fx, 0.0, atol=1e-15)
    np.testing.assert_allclose(
        fy, 0.9 * np.sin(1.65 * np.arctan(0.8 * magic_formula_stiffness(0.16) * np.tan(alpha))), atol=1e-12
    )
    # Combined slip lowers each component below its pure value, and the friction-circle cap
    # binds only where both slips are large (about a tenth of this grid at φ = 0.8).
    grid_l, grid_a = np.meshgrid(np.linspace(-1, 1, 201), np.linspace(-0.35, 0.35, 71))
    fx, fy = magic_formula_forces(grid_l, grid_a, tire(1, mu=0.9, phi=0.8))
    fx0, _ = magic_formula_forces(grid_l, 0 * grid_a, tire(1, mu=0.9))
    _, fy0 = magic_formula_forces(0 * grid_l, grid_a, tire(1, mu=0.9))
    assert np.all(np.abs(fx) <= np.abs(fx0) + 1e-12) and np.all(np.abs(fy) <= np.abs(fy0) + 1e-12)
    capped = np.isclose(np.hypot(fx, fy), 0.9, rtol=0, atol=1e-12) & (np.abs(grid_a) > 1e-9)  # α = 0: the pure peak
    assert 0.01 < capped.mean() < 0.2
    assert np.all(np.abs(grid_l[capped]) > 0.02) and np.all(np.abs(grid_a[capped]) > 0.02)


@pytest.mark.parametrize("model", TIRE_MODELS)
def test_models_are_odd_in_slip_angle_and_bounded(model):
    rng = np.random.default_rng(2)
    lam, alpha = rng.uniform(-1, 1, 500), rng.uniform(-0.5, 0.5, 500)
    params = TireParams(rng.uniform(0.1, 1.5, 500), rng.uniform(0.05, 0.3, 500), rng.uniform(0.5, 1.5, 500))
    fx, fy = tire_forces(model, lam, alpha, params)
    fx_m, fy_m = tire_forces(model, lam, -alpha, params)
    np.testing.assert_allclose(fx_m, fx, atol=1e-12)
    np.testing.assert_allclose(fy_m, -fy, atol=1e-12)
    assert np.all(np.isfinite(fx) & np.isfinite(fy))
    assert np.all(workload(fx, fy, params.mu_max) <= 1.0 + 1e-12)
    # Zero slip, zero force; locked and spinning wheels stay finite.
    z = tire_forces(model, np.zeros(1), np.zeros(1), params.take(np.arange(1)))
    assert abs(z[0][0]) < 1e-9 and abs(z[1][0]) < 1e-9
    ends = tire_forces(model, np.array([-1.0, 1.0]), np.array([0.3, 0.3]), params.take(np.arange(2)))
    assert np.all(np.isfinite(ends[0]) & np.isfinite(ends[1]))


def test_numerical_optimum_recovers_the_closed_form_on_the_lambda_method_model():
    slip, alpha, value = best_slip_pair("lambda_method", THETA, tire(7), 0.35)
    np.testing.assert_allclose(value, 1.0, atol=1e-8)
    np.testing.assert_allclose(slip, SLIP_REF, atol=1e-4)
    np.testing.assert_allclose(alpha, ALPHA_REF, atol=1e-4)


def test_numerical_optima_agree_with_a_brute_force_grid_at_the_parameter_edges():
    """The searches cover |λ| ≤ 1 (a soft tire with a late peak), for every model."""
    rng = np.random.default_rng(3)
    lam, alpha = np.meshgrid(np.linspace(-1, 1, 801), np.linspace(0, 0.35, 141))
    for model in TIRE_MODELS:
        for lambda_p0, phi in ((0.5, 0.2), (0.02, 2.0), (0.16, 0.8)):
            params = tire(1, lambda_p0=lambda_p0, phi=phi)
            theta = rng.uniform(0, np.pi, 3)
            _, _, value = best_slip_pair(model, theta, tire(3, lambda_p0=lambda_p0, phi=phi), 0.35)
            fx, fy = tire_forces(model, lam, alpha, params)
            for k, t in enumerate(theta):
                brute = np.max(fx * np.cos(t) + fy * np.sin(t))
                assert value[k] >= brute - 1e-6 and value[k] <= 1.0 + 1e-9
            angles = np.array([[0.05, 0.2, 0.35]])
            _, eta = best_slip_for_angle(model, angles, params, np.array([True]))
            for k, a in enumerate(angles[0]):
                fx, fy = tire_forces(model, np.linspace(0, 1, 4001), np.full(4001, a), params)
                assert eta[0, k] >= np.max(np.where(fx > 0, np.hypot(fx, fy), 0.0)) - 1e-6


@pytest.mark.parametrize("model", ["brush", "magic_formula"])
def test_numerical_optimum_reaches_the_limit_in_the_wanted_direction(model):
    slip, alpha, value = best_slip_pair(model, THETA, tire(7), 0.35)
    fx, fy = tire_forces(model, slip, alpha, tire(7))
    np.testing.assert_allclose(value, 1.0, atol=1e-6)
    np.testing.assert_allclose(direction_deg(fx, fy), THETA_DEG, atol=0.05)
    # The least slip among the optimal points: any smaller scaling of the pair is worse.
    smaller_fx, smaller_fy = tire_forces(model, 0.98 * slip, 0.98 * alpha, tire(7))
    assert np.all(smaller_fx * np.cos(THETA) + smaller_fy * np.sin(THETA) < value - 1e-9)


def test_lambda_method_slip_for_a_slip_angle():
    alpha = np.array([0.0, 0.05, 0.1, 0.15])
    traction = lambda_method_slip_for_angle(alpha, 0.16, False)
    braking = lambda_method_slip_for_angle(alpha, 0.16, True)
    assert traction[0] == pytest.approx(0.16) and braking[0] == pytest.approx(-0.16)
    np.testing.assert_allclose(combined_slip_magnitude(traction, alpha), 0.16, atol=1e-12)
    np.testing.assert_allclose(combined_slip_magnitude(braking, alpha), 0.16, atol=1e-12)
    # Consistent with the direction formulas in the traction branch.
    slip, a = optimal_slip_pair(np.deg2rad([20.0, 50.0]), 0.16)
    np.testing.assert_allclose(lambda_method_slip_for_angle(a, 0.16, False), slip, atol=1e-12)
    # Beyond |sin α| = λp0: the least combined slip, purely lateral slip velocity.
    assert lambda_method_slip_for_angle(np.array([0.3]), 0.16, False)[0] == pytest.approx(1 - np.cos(0.3))


def test_fixed_slip_loses_workload_at_large_slip_angles_where_friction_falls_past_the_peak():
    """Thesis Fig. 41 vs 42 on the λ-Method tire model with a Magic Formula μ(λ)."""
    alpha = np.array([0.05, 0.1, 0.15, 0.2])
    for braking in (False, True):
        variable = lambda_method_slip_for_angle(alpha, 0.16, braking)
        fixed = np.full(4, -0.16 if braking else 0.16)
        eta_variable = workload(*lambda_method_forces(variable, alpha, tire(4)), 1.0)
        eta_fixed = workload(*lambda_method_forces(fixed, alpha, tire(4)), 1.0)
        assert np.all(eta_fixed < eta_variable - 1e-4)
        assert np.all(np.diff(eta_fixed) < 0)  # the loss grows with α


def test_on_the_combined_magic_formula_fixed_slip_does_not_lose_workload():
    """Measured, against the expectation (docs/design.md#not-reproduced): the PAC2002 weights shift the combined f_x
    peak to larger slip as α grows, so λ* = λp0 keeps η at the limit, while the λ-Method's
    smaller slip falls short at large α (docs/results.md)."""
    alpha = np.array([0.1, 0.2, 0.25, 0.3])
    variable = lambda_method_slip_for_angle(alpha, 0.16, False)
    eta_variable = workload(*magic_formula_forces(variable, alpha, tire(4)), 1.0)
    eta_fixed = workload(*magic_formula_forces(np.full(4, 0.16), alpha, tire(4)), 1.0)
    assert np.all(eta_fixed >= eta_variable - 1e-12)
    assert eta_fixed[-1] > eta_variable[-1] + 0.01


@pytest.mark.parametrize("model", TIRE_MODELS)
def test_best_slip_for_angle_beats_both_rules(model):
    alpha = np.linspace(0.0, 0.3, 7)[None, :].repeat(2, axis=0)
    forward = np.array([True, False])
    slip, eta = best_slip_for_angle(model, alpha, tire(2), forward)
    assert np.all(slip[0] >= 0) and np.all(slip[1] <= 0)
    rows = tire(2).column()
    for rule in (
        lambda_method_slip_for_angle(alpha, 0.16, ~forward[:, None]),
        np.where(forward[:, None], 0.16, -0.16) + 0 * alpha,
    ):
        fx, fy = tire_forces(model, rule, alpha, rows)
        assert np.all(eta >= workload(fx, fy, 1.0) - 1e-7)


def test_plot_script_writes_the_figure_and_rejects_bad_arguments(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    out = tmp_path / "tires.png"
    done = subprocess.run(
        [sys.executable, "tools/plot_tires.py", "--out", str(out)],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert out.stat().st_size > 10_000
    bad = subprocess.run(
        [sys.executable, "tools/plot_tires.py", "--phi", "0", "--out", str(tmp_path / "bad.png")],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and "--phi" in bad.stderr and not (tmp_path / "bad.png").exists()
