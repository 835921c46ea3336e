"""Tractor half-car physics (docs/design.md#tractor-half-car): modes, equilibrium, gas spring, valve, end stops,
energy and integration accuracy."""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pytest

from envs.core.plants.halfcar import (
    TRACTOR_BOUNDS,
    HalfCarState,
    TractorParams,
    ValveParams,
    ValveState,
    body_mass_matrix,
    command_for_damping,
    current_for_damping,
    current_from_command,
    damping_from_current,
    explicit_step_limits,
    gas_spring,
    halfcar_forces,
    halfcar_step,
    modal_frequencies,
    spring_force,
    spring_stiffness_max,
    tractor_problems,
    valve_response,
)

PARAMS = TractorParams()


def simulate_free(
    params: TractorParams, damping: float, initial: tuple[float, float, float], seconds: float, dt: float = 1e-3
) -> np.ndarray:
    """Free response on a flat road from displacements (heave, pitch, axle): (steps, 3)."""
    state = HalfCarState.zeros((1,))
    state.heave[:], state.pitch[:], state.axle[:] = initial
    gas = gas_spring(params)
    mass_inverse = np.linalg.inv(body_mass_matrix(params))
    zero = np.zeros((1,))
    out = []
    for _ in range(int(round(seconds / dt))):
        f = halfcar_forces(state, np.full(1, damping), zero, zero, zero, zero, params, gas, mass_inverse)
        halfcar_step(state, f, dt)
        out.append([state.heave[0], state.pitch[0], state.axle[0]])
    return np.array(out)


def era_frequencies(outputs: np.ndarray, dt: float, order: int, rows: int = 40) -> np.ndarray:
    """Eigensystem realisation (Juang & Pappa 1985) of a free response: damped modal
    frequencies [Hz], ascending, of a model of `order` states fitted to outputs (steps, m)."""
    columns = outputs.shape[0] - rows - 1
    hankel = np.vstack([outputs[i : i + columns].T for i in range(rows)])
    shifted = np.vstack([outputs[i + 1 : i + 1 + columns].T for i in range(rows)])
    u, sigma, vt = np.linalg.svd(hankel, full_matrices=False)
    u, sigma, vt = u[:, :order], sigma[:order], vt[:order]
    root = np.diag(sigma**-0.5)
    system = root @ u.T @ shifted @ vt.T @ root
    poles = np.log(np.linalg.eigvals(system).astype(complex)) / dt
    return np.sort(np.abs(poles.imag[poles.imag > 0])) / (2 * np.pi)


def test_modal_frequencies_match_design_values():
    """Undamped modes of the documented parameters: docs/design.md#tractor-half-car says ≈ 1.4, 2.1, 7 Hz."""
    bounce, pitch, hop = modal_frequencies(PARAMS)
    assert bounce == pytest.approx(1.4, rel=0.10)
    assert pitch == pytest.approx(2.1, rel=0.10)
    assert hop == pytest.approx(7.0, rel=0.10)


@pytest.mark.parametrize("spring_model", ["gas", "linear"])
def test_free_response_shows_the_linear_modal_frequencies(spring_model):
    """The simulated passive tractor's free response (gas spring and unilateral tires
    included), identified by ERA, has the damped frequencies of the linear modal analysis
    (bounce, pitch, wheel hop). Sub-millimetre amplitudes keep the gas spring's
    nonlinearity out of the heavily damped (ζ ≈ 0.6) wheel-hop mode's identification."""
    params = TractorParams(spring_model=spring_model)
    dt = 1e-3
    response = simulate_free(params, params.passive_damping, (4e-4, 2e-4, 3e-4), seconds=3.0, dt=dt)
    identified = era_frequencies(response[::2], 2 * dt, order=6, rows=20)
    predicted = modal_frequencies(params, params.passive_damping)
    assert identified.shape == (3,)
    np.testing.assert_allclose(identified, predicted, rtol=0.10)
    np.testing.assert_allclose(identified, predicted, rtol=0.03)  # measured: within 1.8 %


def test_static_equilibrium_holds_at_rest():
    response = simulate_free(PARAMS, PARAMS.passive_damping, (0.0, 0.0, 0.0), seconds=1.0)
    assert np.abs(response).max() < 1e-12


def test_static_loads_follow_the_geometry():
    """2000 kg of the body rest on the front axle (docs/design.md#tractor-half-car), the rest on the rear tire."""
    assert PARAMS.front_sprung_load / 9.81 == pytest.approx(2000.0)
    total = (PARAMS.body_mass + PARAMS.front_axle_mass + PARAMS.rear_axle_mass) * 9.81
    assert PARAMS.front_tire_load + PARAMS.rear_tire_load == pytest.approx(total)


def test_gas_spring_carries_the_static_load_and_stiffens_in_compression():
    gas = gas_spring(PARAMS)
    assert float(spring_force(np.array(0.0), PARAMS, gas)) == pytest.approx(PARAMS.front_sprung_load)
    step = 1e-6
    numeric = (spring_force(np.array(step), PARAMS, gas) - spring_force(np.array(-step), PARAMS, gas)) / (2 * step)
    assert float(numeric) == pytest.approx(gas.stiffness, rel=1e-6)
    assert gas.stiffness == pytest.approx(3.0e5, rel=0.05)  # docs/design.md#gas-spring-and-valve: k_f ≈ 3.0e5 N/m
    s = np.linspace(-PARAMS.travel, PARAMS.travel, 11)
    stiffness = np.diff(spring_force(s, PARAMS, gas)) / np.diff(s)
    assert np.all(np.diff(stiffness) > 0)  # progressive: a gas spring, not a linear one


def test_linear_spring_model_matches_the_documented_stiffness():
    linear = TractorParams(spring_model="linear")
    force = spring_force(np.array([0.0, 0.01]), linear, gas_spring(linear))
    assert force[1] - force[0] == pytest.approx(3.0e5 * 0.01)


def test_valve_map_threshold_range_and_inverse():
    valve = ValveParams()
    assert damping_from_current(np.array([0.0, 0.5, 0.575]), valve) == pytest.approx([5e3, 5e3, 5e3])
    assert float(damping_from_current(np.array(1.5), valve)) == pytest.approx(3e4)
    c = np.linspace(5e3, 3e4, 7)
    assert damping_from_current(current_for_damping(c, valve), valve) == pytest.approx(c)
    assert damping_from_current(current_from_command(command_for_damping(c, valve), valve), valve) == pytest.approx(c)


def sequential_valve(current: np.ndarray, valve: ValveParams, dt: float, lagged: float, effective: float) -> np.ndarray:
    """Reference: the lag and the play operator advanced one substep at a time."""
    out = []
    for i in current:
        lagged += (i - lagged) * (1 - np.exp(-dt / valve.time_constant))
        effective = min(max(effective, lagged - valve.hysteresis / 2), lagged + valve.hysteresis / 2)
        out.append(float(damping_from_current(np.array(effective), valve)))
    return np.array(out)


def test_valve_response_equals_the_sequential_lag_and_play_operator():
    valve = ValveParams()
    rng = np.random.default_rng(0)
    commands = rng.uniform(0.0, 1.5, 30)
    state = ValveState(np.array([0.8]), np.array([0.8]))
    batched = np.concatenate([valve_response(state, np.array([i]), valve, 2e-3, 10)[0] for i in commands])
    reference = sequential_valve(np.repeat(commands, 10), valve, 2e-3, 0.8, 0.8)
    np.testing.assert_allclose(batched, reference, rtol=1e-12)


def test_valve_10_percent_step_settles_within_100_ms():
    """Table 2: a 10 % current step responds in < 100 ms (95 % of the step)."""
    valve = ValveParams(hysteresis=0.0)
    state = ValveState(np.array([1.0]), np.array([1.0]))
    c0 = float(damping_from_current(np.array(1.0), valve))
    c = valve_response(state, np.array([1.1]), valve, 1e-3, 200)[0]
    c1 = float(damping_from_current(np.array(1.1), valve))
    reached = np.flatnonzero(c - c0 >= 0.95 * (c1 - c0))[0] + 1
    assert reached * 1e-3 < 0.100


def test_damper_never_adds_energy():
    """The damper force on the body is c·ṡ with c ≥ 0: its power input −c ṡ² ≤ 0 for any
    valve command sequence, so a semi-active damper cannot pump energy in."""
    valve = ValveParams()
    rng = np.random.default_rng(1)
    state = HalfCarState.zeros((64,))
    state.heave_rate[:] = rng.normal(0, 0.2, 64)
    state.axle_rate[:] = rng.normal(0, 0.3, 64)
    vs = ValveState(np.full(64, 0.8), np.full(64, 0.8))
    gas, mass_inverse = gas_spring(PARAMS), np.linalg.inv(body_mass_matrix(PARAMS))
    zero = np.zeros(64)
    for _ in range(100):
        damping = valve_response(vs, rng.uniform(0, 1.5, 64), valve, 2e-3, 10)
        for k in range(10):
            f = halfcar_forces(state, damping[:, k], zero, zero, zero, zero, PARAMS, gas, mass_inverse)
            assert np.all(damping[:, k] >= valve.damping_min)
            assert np.all(-f.damper * f.compression_rate <= 0.0)
            halfcar_step(state, f, 2e-3)


def test_end_stops_bound_the_travel_and_stay_stable():
    """A 15 cm step under the front tire at rest (an instantaneous one: the harshest input):
    the buffers catch the axle within 20 mm past the 55 mm travel, the integration at the
    2 ms default substep stays finite, and the motion decays."""
    state = HalfCarState.zeros((1,))
    gas, mass_inverse = gas_spring(PARAMS), np.linalg.inv(body_mass_matrix(PARAMS))
    road, zero = np.full(1, 0.15), np.zeros(1)
    deflection = []
    for _ in range(3000):
        f = halfcar_forces(state, np.full(1, 5e3), road, zero, road * 0, zero, PARAMS, gas, mass_inverse)
        halfcar_step(state, f, 2e-3)
        deflection.append(f.compression[0])
    deflection = np.array(deflection)
    assert np.all(np.isfinite(deflection))
    assert deflection.max() > PARAMS.travel  # the step does reach the buffer
    assert deflection.max() < PARAMS.travel + 0.020
    assert np.ptp(deflection[-500:]) < 0.2 * np.ptp(deflection[:500])


def test_tractor_bounds_cover_every_field_and_hold_the_prototype():
    assert set(TRACTOR_BOUNDS) == {f.name for f in fields(TractorParams)} - {"spring_model"}
    for name, (low, high) in TRACTOR_BOUNDS.items():
        assert low <= getattr(PARAMS, name) <= high, name
    assert tractor_problems(PARAMS) == [] and tractor_problems(TractorParams(spring_model="linear")) == []


@pytest.mark.parametrize(
    "overrides, words",
    [
        ({"rod_diameter": 0.05}, "rod_diameter"),
        ({"rod_pressure": 10e5}, "precharge_rod"),
        ({"precharge_piston": 100e5}, "precharge_piston"),
        ({"piston_diameter": 0.025, "rod_diameter": 0.012, "cylinders": 1}, "350 bar"),
        ({"travel": 0.15}, "accumulator_piston"),
        ({"tire_stiffness": 1e5}, "rear tyre deflection"),
    ],
)
def test_tractors_the_model_cannot_represent_are_named_by_field(overrides, words):
    problems = tractor_problems(replace(PARAMS, **overrides))
    assert any(words in problem for problem in problems), problems


def test_spring_stiffness_max_is_the_gas_springs_stiffest_point_within_the_travel():
    gas = gas_spring(PARAMS)
    s = np.linspace(-PARAMS.travel, PARAMS.travel, 2001)
    tangent = np.gradient(spring_force(s, PARAMS, gas), s)
    assert spring_stiffness_max(PARAMS, gas) == pytest.approx(tangent.max(), rel=1e-3)
    assert spring_stiffness_max(PARAMS, gas) > 2.0 * gas.stiffness  # the old 2× estimate fell short


def test_explicit_step_limits_cover_the_body_modes():
    """A light, short-coupled pitching body on a heavy front axle: its pitch mode, not the
    axle's, is the fastest. The front-axle-only estimate (ω dt 0.38 at 100 Hz) accepted it and
    the tractor diverged; the full-model limit reports ω dt > 2 there, and where it
    allows (≤ 0.5) the free response stays finite and decays."""
    params = replace(PARAMS, front_axle_mass=2000.0, rear_axle_mass=100.0, pitch_inertia=100.0, cg_to_front=2.5)
    valve = ValveParams()
    stiff, _ = explicit_step_limits(params, valve, 1e-2)
    assert stiff > 2.0
    diverged = simulate_free(params, params.passive_damping, (0.0, 1e-3, 0.0), 2.0, dt=1e-2)
    assert not np.abs(diverged).max() < 1.0  # a milliradian grows past 1e190
    dt = 1e-2 * 0.5 / stiff
    stiff, damped = explicit_step_limits(params, valve, dt)
    assert stiff <= 0.5 + 1e-9
    response = simulate_free(params, params.passive_damping, (0.0, 1e-3, 0.0), 2.0, dt=dt)
    assert np.all(np.isfinite(response)) and np.abs(response[-100:, 1]).max() < 1e-4
