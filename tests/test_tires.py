"""Slip definitions and λ-μ curves (docs/design.md#tires)."""

import numpy as np
import pytest

from envs.core.roads.surfaces import SURFACES, friction_coefficient, magic_formula_surface
from envs.core.tires.curves import (
    burckhardt,
    burckhardt_peak,
    magic_formula,
    magic_formula_stiffness,
    slip_ratio,
    slip_ratio_and_slope,
    wheel_speed_for_slip,
)


def test_slip_ratio_definition_and_bounds():
    vw = np.array([12.0, 8.0, 0.05, 0.0, 3.0])
    v = np.array([10.0, 10.0, 0.0, 0.0, 0.0])
    lam = slip_ratio(vw, v)
    np.testing.assert_allclose(lam[:2], [2.0 / 12.0, -2.0 / 10.0])
    assert lam[3] == 0.0
    assert np.all(np.abs(lam) <= 1.0)
    assert lam[4] == pytest.approx(1.0)  # wheel spinning on a car at rest
    # Wheel and car in opposite directions: the formula's ±2 is clipped to a full slide.
    np.testing.assert_array_equal(slip_ratio(np.array([-1.0, 1.0]), np.array([1.0, -2.0])), [-1.0, 1.0])


def test_slip_slope_matches_finite_difference():
    rng = np.random.default_rng(0)
    vw = rng.uniform(0.5, 30.0, 200)
    v = rng.uniform(0.5, 30.0, 200)
    _, slope = slip_ratio_and_slope(vw, v)
    h = 1e-6
    numeric = (slip_ratio(vw + h, v) - slip_ratio(vw - h, v)) / (2 * h)
    np.testing.assert_allclose(slope, numeric, rtol=1e-5, atol=1e-8)


def test_wheel_speed_for_slip_inverts_slip_ratio():
    v = np.linspace(0.5, 30.0, 50)
    for lam in (-0.3, -0.05, 0.0, 0.02, 0.16, 0.5):
        np.testing.assert_allclose(slip_ratio(wheel_speed_for_slip(v, lam), v), lam, atol=1e-12)


def test_magic_formula_peak_at_lambda_p0():
    b = magic_formula_stiffness(0.16, 1.65)
    assert b == pytest.approx(8.777, abs=1e-3)  # docs/design.md#tires: C = 1.65, B = 8.777 → λp0 = 0.16
    lam = np.linspace(0.0, 1.0, 100001)
    mu, _ = magic_formula(lam, 0.8, b, 1.65, 0.0)
    assert lam[np.argmax(mu)] == pytest.approx(0.16, abs=1e-4)
    assert mu.max() == pytest.approx(0.8, rel=1e-9)


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_burckhardt_peak_formula(name):
    surface = SURFACES[name]
    c1, c2, c3 = surface.params[6:9]
    lam = np.linspace(0.0, 1.0, 200001)
    mu, _ = burckhardt(lam, c1, c2, c3)
    if c3 > 0:
        assert surface.slip_peak == pytest.approx(lam[np.argmax(mu)], abs=1e-4)
        assert surface.mu_max == pytest.approx(mu.max(), rel=1e-6)
    else:  # ice: monotone; the peak is where 99 % of c1 is reached
        assert burckhardt(np.array(surface.slip_peak), c1, c2, c3)[0] == pytest.approx(0.99 * c1)
        assert surface.mu_max == c1


def test_standard_surface_values():
    # Burckhardt table: dry asphalt peaks near λ = 0.17 with μ ≈ 1.17; snow near 0.06, 0.19.
    assert SURFACES["dry_asphalt"].slip_peak == pytest.approx(0.170, abs=2e-3)
    assert SURFACES["dry_asphalt"].mu_max == pytest.approx(1.17, abs=0.01)
    assert SURFACES["snow"].slip_peak == pytest.approx(0.060, abs=2e-3)
    assert burckhardt_peak(0.05, 306.39, 0.0)[1] == 0.05


@pytest.mark.parametrize("surface", [SURFACES["wet_asphalt"], magic_formula_surface(0.5, 0.16)])
def test_curves_are_odd_and_derivatives_match(surface):
    lam = np.linspace(-0.9, 0.9, 181)
    vec = surface.vector
    mu, dmu = friction_coefficient(lam, vec)
    np.testing.assert_allclose(mu, -mu[::-1], atol=1e-12)
    h = 1e-6
    numeric = (friction_coefficient(lam + h, vec)[0] - friction_coefficient(lam - h, vec)[0]) / (2 * h)
    mask = np.abs(lam) > 1e-3  # the Burckhardt curve has a kink at 0
    np.testing.assert_allclose(dmu[mask], numeric[mask], rtol=1e-4, atol=1e-6)
