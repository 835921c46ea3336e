"""Stick-slip friction library (DESIGN §2.5, Jeon-2000 eqs. 2–6, 33–35, Table 1)."""

import numpy as np
import pytest

from envs.core.friction import KarnoppParams, LuGreParams, PlantState, karnopp_friction, karnopp_step, lugre_step, stribeck_curve, stribeck_force

LUGRE = LuGreParams()


def test_stribeck_curve_limits():
    assert stribeck_curve(np.array([0.0]), LUGRE)[0] == pytest.approx(LUGRE.static)
    assert stribeck_curve(np.array([1.0]), LUGRE)[0] == pytest.approx(LUGRE.coulomb)
    v = np.array([-0.01, 0.01])
    np.testing.assert_allclose(stribeck_force(v, LUGRE), [-(1.0 + 0.004), 1.0 + 0.004], rtol=1e-9)


@pytest.mark.parametrize("velocity", [1e-4, 1e-3, 1e-2, 1e-1, 1.0, -3e-3])
def test_lugre_steady_state_is_the_stribeck_curve(velocity):
    """At constant velocity the friction settles at g(v) sgn(v) + σ2 v (within 1 %)."""
    state = PlantState(np.zeros(1), np.full(1, velocity), np.zeros(1))
    heavy = np.full(1, 1e15)  # holds the velocity: the friction cannot slow it down
    settle = 10.0 * LUGRE.static / (LUGRE.sigma0 * abs(velocity))  # ten bristle time constants
    steps = int(np.ceil(settle / 1e-4))
    for _ in range(steps):
        friction = lugre_step(state, np.zeros(1), heavy, LUGRE, 1e-4)
    assert state.velocity[0] == pytest.approx(velocity, rel=1e-9)
    assert friction[0] == pytest.approx(stribeck_force(np.array([velocity]), LUGRE)[0], rel=0.01)


def explicit_reference(force: float, duration: float, dt: float = 1e-6) -> tuple[float, float, float]:
    """(x, v, z) of the plant (m = 1) under a constant force, explicit Euler at 1 µs."""
    p = LUGRE
    x = v = z = 0.0
    for _ in range(int(round(duration / dt))):
        g = p.coulomb + (p.static - p.coulomb) * np.exp(-((v / p.stribeck_velocity) ** 2))
        z_rate = v - p.sigma0 * abs(v) * z / g
        friction = p.sigma0 * z + p.sigma1 * z_rate + p.sigma2 * v
        x, v, z = x + dt * v, v + dt * (force - friction), z + dt * z_rate
    return x, v, z


@pytest.mark.parametrize("force", [0.3, 0.9, -0.6])
def test_presliding_below_coulomb_friction_settles_at_bristle_scale(force):
    """A constant |u| < F_c does not make the mass slide: the bristles carry u (z = u/σ0) and the
    mass settles micrometres away. The step's transient adds a presliding drift to u/σ0 that
    grows as u nears F_c: 10 µm at 0.6 N, 37 µm at 0.9 N (the fine explicit reference agrees)."""
    state = PlantState.zeros(1)
    for _ in range(5000):  # 0.5 s at 1e-4 s
        lugre_step(state, np.full(1, force), np.ones(1), LUGRE, 1e-4)
    assert abs(state.velocity[0]) < 1e-7
    assert state.bristle[0] == pytest.approx(force / LUGRE.sigma0, rel=1e-3)
    assert abs(force / LUGRE.sigma0) <= abs(state.position[0]) < 1e-4 and np.sign(state.position[0]) == np.sign(force)
    x_ref, _, _ = explicit_reference(float(force), 0.5)
    assert state.position[0] == pytest.approx(x_ref, rel=0.02)


def test_exact_bristle_update_is_stable_where_explicit_euler_is_not():
    """Sliding at 6 m/s (the paper's peak speed): bristle rate ≈ 6e5 1/s."""
    state = PlantState(np.zeros(1), np.full(1, 6.0), np.zeros(1))
    heavy = np.full(1, 1e15)
    for _ in range(100):
        friction = lugre_step(state, np.zeros(1), heavy, LUGRE, 1e-4)
    assert friction[0] == pytest.approx(stribeck_force(np.array([6.0]), LUGRE)[0], rel=1e-3)
    z, v = 0.0, 6.0
    for _ in range(20):  # explicit Euler on ż = v − σ0|v|z/g(v) at the same step
        z += 1e-4 * (v - LUGRE.sigma0 * abs(v) * z / stribeck_curve(np.array([v]), LUGRE)[0])
    assert abs(z) > 1e6 * LUGRE.coulomb / LUGRE.sigma0


def test_lugre_breakaway_above_static_friction():
    state = PlantState.zeros(1)
    for _ in range(5000):
        lugre_step(state, np.full(1, 1.6), np.ones(1), LUGRE, 1e-4)
    assert state.velocity[0] > 0.01 and state.position[0] > 1e-4  # sliding, far beyond the bristles


def test_karnopp_sticks_below_static_and_slides_above():
    p = KarnoppParams()
    friction, held = karnopp_friction(np.array([0.0, 0.0, 1e-4, 0.1]), np.array([1.2, 2.0, -0.5, 0.0]), p)
    np.testing.assert_allclose(friction, [1.2, 1.5, -0.5, 1.0 + 0.04])
    np.testing.assert_array_equal(held, [True, False, True, False])
    state = PlantState(np.zeros(2), np.array([5e-4, 0.0]), np.zeros(2))
    karnopp_step(state, np.array([1.0, 2.0]), np.ones(2), p, 1e-3)
    assert state.velocity[0] == 0.0  # inside the band with |u| < F_s: held
    assert state.velocity[1] == pytest.approx(1e-3 * (2.0 - 1.5))  # breaks away against F_s
