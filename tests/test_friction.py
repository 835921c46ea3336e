"""Stick-slip friction library (docs/design.md#stick-slip-friction, Jeon-2000 eqs. 2–6, 33–35, Table 1)."""

import numpy as np
import pytest

from envs.core.plants.friction import (
    KarnoppParams,
    LuGreParams,
    PlantState,
    bristle_rate,
    bristle_weights,
    karnopp_friction,
    karnopp_step,
    lugre_step,
    stribeck_curve,
    stribeck_force,
)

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


def lugre_draws(rng: np.random.Generator, n: int, passive: bool = False) -> tuple[LuGreParams, np.ndarray]:
    """(parameters, masses) drawn over StickSlip-v0's keyword ranges or wider, log-uniform where they
    span decades.

    `passive`: σ1 drawn below σ2 F_c/(F_s − F_c), where ½ m v² + ½ σ0 z² cannot grow on the
    bristle's invariant set |z| ≤ F_s/σ0 (module docstring).
    """

    def log_uniform(low: float, high: float) -> np.ndarray:
        return np.exp(rng.uniform(np.log(low), np.log(high), n))

    coulomb = rng.uniform(0.0, 100.0, n) * rng.choice([1e-3, 1.0], n)
    static = coulomb + rng.uniform(0.0, 1.0, n) ** 2 * (100.0 - coulomb)
    sigma1 = np.where(rng.uniform(size=n) < 0.1, 0.0, log_uniform(1e-3, 1e5))
    sigma2 = np.where(rng.uniform(size=n) < 0.1, 0.0, log_uniform(1e-3, 100.0))
    if passive:
        sigma1 = np.minimum(sigma1, rng.uniform(0.0, 1.0, n) * sigma2 * coulomb / np.maximum(static - coulomb, 1e-300))
    p = LuGreParams(log_uniform(1e2, 1e8), sigma1, sigma2, coulomb, static, log_uniform(1e-6, 1.0))
    return p, log_uniform(0.01, 100.0)


def plant_energy(state: PlantState, mass: np.ndarray, p: LuGreParams) -> np.ndarray:
    """½ m v² + ½ σ0 z²: the mass's kinetic energy and the bristles' elastic energy."""
    return 0.5 * mass * state.velocity**2 + 0.5 * p.sigma0 * state.bristle**2


def free_states(rng: np.random.Generator, p: LuGreParams, deflection: np.ndarray) -> PlantState:
    """Velocities of either sign from 0.1 µm/s to 10 m/s, bristles anywhere within ±deflection."""
    n = deflection.size
    velocity = rng.choice([-1.0, 1.0], n) * np.exp(rng.uniform(np.log(1e-7), np.log(10.0), n))
    return PlantState(np.zeros(n), velocity, rng.uniform(-1.0, 1.0, n) * deflection)


def assert_never_gains_energy(state: PlantState, mass: np.ndarray, p: LuGreParams, dt: float, steps: int) -> np.ndarray:
    """Steps the free plant (u = 0), asserting E_{k+1} ≤ E_k at every step; returns velocity reversals per row."""
    energy, reversals = plant_energy(state, mass, p), np.zeros(mass.size)
    for _ in range(steps):
        before = state.velocity
        lugre_step(state, np.zeros(mass.size), mass, p, dt)
        reversals += before * state.velocity < 0
        new = plant_energy(state, mass, p)
        gain = (new - energy) / np.maximum(energy, 1e-300)
        assert gain.max() <= 1e-12, f"relative energy gain {gain.max():.3g} at dt = {dt}"
        energy = new
    return reversals


@pytest.mark.parametrize("dt", [1e-5, 1e-4, 1e-3])
def test_free_mass_on_table_1_never_gains_energy_at_reversals(dt):
    """Table 1, u = 0, from sliding and presliding states (|z| ≤ g(v)/σ0): the bristle spring
    turns the mass round several times and E = ½ m v² + ½ σ0 z² falls at every step (a step that
    moved z with the old velocity gained σ0 dt²/m of E at each reversal: 1e-3 at 0.1 ms)."""
    rng = np.random.default_rng(3)
    p, n = LUGRE, 500
    state = free_states(rng, p, np.zeros(n))
    state.bristle = rng.uniform(-1.0, 1.0, n) * stribeck_curve(state.velocity, p) / p.sigma0
    stops = np.abs(state.velocity) < 0.01  # these stop within the 50 ms and swing on the bristles
    reversals = assert_never_gains_energy(state, np.ones(n), p, dt, int(round(0.05 / dt)))
    assert stops.sum() > 100 and np.all(reversals[stops] >= 3)


@pytest.mark.parametrize("dt", [1e-6, 1e-4, 1e-2, 1.0])
def test_free_mass_never_gains_energy_over_the_parameter_ranges(dt):
    """Random plants over the env's ranges with σ1 in the passive set, bristles anywhere in their
    invariant set |z| ≤ F_s/σ0, u = 0: E never grows, at step sizes from 1 µs to 1 s."""
    rng = np.random.default_rng(int(round(-np.log10(dt))))
    p, mass = lugre_draws(rng, 2000, passive=True)
    state = free_states(rng, p, p.static / p.sigma0)
    reversals = assert_never_gains_energy(state, mass, p, dt, 1000)
    assert reversals.sum() > 1000  # reversals of stiff, light plants, and at large steps of most


def test_lugre_step_energy_balance_is_the_model_dissipation():
    """For any parameters and force: E' − E = dt (u v' − Q) − ½ m (Δv)² − (φ − ½) σ0 (Δz)², with
    Q = σ0 a z_φ² − σ1 a z_φ v' + (σ1 + σ2) v'² the model's dissipation rate at (z_φ, v')."""
    rng = np.random.default_rng(7)
    for dt in (1e-6, 1e-4, 1e-2):
        p, mass = lugre_draws(rng, 5000)
        state = free_states(rng, p, p.static / p.sigma0)
        v, z, force = state.velocity, state.bristle, rng.normal(0.0, 10.0, mass.size)
        before = plant_energy(state, mass, p)
        lugre_step(state, force, mass, p, dt)
        rate = bristle_rate(v, p)
        weight = bristle_weights(rate * dt)[2]
        v1, z1 = state.velocity, state.bristle
        z_phi = weight * z1 + (1.0 - weight) * z
        terms = [dt * force * v1, -dt * p.sigma0 * rate * z_phi**2, dt * p.sigma1 * rate * z_phi * v1]
        terms += [-dt * (p.sigma1 + p.sigma2) * v1**2, -0.5 * mass * (v1 - v) ** 2]
        terms += [-(weight - 0.5) * p.sigma0 * (z1 - z) ** 2]
        scale = before + plant_energy(state, mass, p) + sum(np.abs(t) for t in terms)
        np.testing.assert_array_less(np.abs(plant_energy(state, mass, p) - before - sum(terms)), 1e-10 * scale)


def test_bristle_weights_are_the_exact_update():
    """z' = z e^(−x) + v (1 − e^(−x))/a with (z' − z)/dt = v − a z_φ: φ ∈ [½, 1], continuous at the
    series switch, ½ at rest and 1 at infinite rate (no friction: g = 0)."""
    x = np.array([0.0, 1e-9, 1e-2 * (1 - 1e-12), 1e-2, 0.1, 1.0, 60.0, 1e12, np.inf])
    relaxed, mean, weight = bristle_weights(x)
    np.testing.assert_allclose(relaxed, -np.expm1(-x), rtol=1e-15)
    np.testing.assert_allclose(weight[[0, -1]], [0.5, 1.0])
    assert np.all(np.diff(weight) >= -1e-13)
    assert abs(weight[3] - weight[2]) < 1e-13 and abs(mean[3] - mean[2]) < 1e-13
    finite = slice(1, -2)  # 0 < x ≤ 60: the exact update against its closed form
    a, dt, z, v = x[finite] / 1e-4, 1e-4, 2e-6, 3e-2
    exact = z * np.exp(-x[finite]) + v * relaxed[finite] / a
    z_phi = weight[finite] * exact + (1 - weight[finite]) * z
    np.testing.assert_allclose((exact - z) / dt, v - a * z_phi, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(z + dt * mean[finite] * (v - a * z), exact, rtol=1e-12)
    frictionless = LuGreParams(sigma2=0.0, coulomb=0.0, static=0.0)  # g ≡ 0: the bristles never hold
    np.testing.assert_array_equal(bristle_rate(np.array([0.0, 1.0]), frictionless) > [-1.0, 1e250], True)
    assert bristle_rate(np.array([0.0]), frictionless)[0] == 0.0
    state = PlantState(np.zeros(2), np.array([0.0, 1.0]), np.zeros(2))
    friction = lugre_step(state, np.zeros(2), np.ones(2), frictionless, 1e-4)
    outcome = np.concatenate([friction, state.velocity, state.bristle])
    np.testing.assert_allclose(outcome, [0, 0, 0, 1, 0, 0], atol=1e-200)  # the mass coasts, nothing holds it
