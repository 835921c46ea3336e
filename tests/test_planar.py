"""Planar four-wheel vehicle (Cornering-v0's core; docs/design.md#planar-car): steady cornering against the
linear single-track model, load transfer, friction circles, steering actuator."""

from __future__ import annotations

import numpy as np
import pytest

from envs.core.constants import GRAVITY as G
from envs.core.tires.combined_slip import TIRE_MODELS, TireParams, tire_forces
from envs.core.vehicles.planar import (
    PlanarGeometry,
    PlanarState,
    _cornering_residual,
    normal_loads,
    planar_step,
    single_track_yaw_gain,
    steady_cornering,
)
from envs.core.vehicles.presets import FPEV2_KANON as KANON
from envs.core.vehicles.steering import SteeringParams

GEOMETRY = PlanarGeometry.of(KANON)


def tire(n: int, mu: float = 1.0) -> TireParams:
    return TireParams(np.full((n, 4), mu), np.full((n, 4), 0.16), np.full((n, 4), 0.8))


def cruise_torque(speed: float) -> np.ndarray:
    """Per-wheel torque that balances the driving resistance at `speed`."""
    return np.full((1, 4), (KANON.drag_a + KANON.drag_c * speed**2) / 4 * KANON.wheel_radius)


def steady_corner(model: str, speed: float, steer: float, seconds: float = 4.0) -> PlanarState:
    state = PlanarState.rolling(1, speed)
    for _ in range(int(seconds / 0.01)):
        planar_step(
            model, KANON, GEOMETRY, SteeringParams(), state, tire(1), cruise_torque(speed), np.array([steer]), 1e-3, 10
        )
    return state


def cornering_stiffness(model: str) -> float:
    """∂f_y/∂α at zero slip, per unit load."""
    step = 1e-5
    _, fy = tire_forces(model, np.zeros((1, 4)), np.full((1, 4), step), tire(1))
    return float(fy[0, 0] / step)


@pytest.mark.parametrize("model", TIRE_MODELS)
def test_steady_cornering_matches_the_linear_single_track_model(model):
    """Yaw-rate gain and sideslip at 6 m/s for a small steering angle on high μ: within 5 %
    (docs/design.md#reference-numbers). Cornering stiffness ∝ load makes the Kanon neutral-steering: r/δ = V/L."""
    speed, steer = 6.0, 0.01
    state = steady_corner(model, speed, steer)
    c = cornering_stiffness(model)
    front_load = KANON.mass * G * KANON.l_rear / KANON.wheelbase
    c_front, c_rear = c * front_load, c * (KANON.mass * G - front_load)
    gain = single_track_yaw_gain(KANON, c_front, c_rear, speed)
    assert state.yaw_rate[0] / state.steer[0] == pytest.approx(gain, rel=0.05)
    assert gain == pytest.approx(speed / KANON.wheelbase, rel=1e-9)
    sideslip = (
        steer * (KANON.l_rear - KANON.mass * KANON.l_front * speed**2 / (KANON.wheelbase * c_rear)) / KANON.wheelbase
    )
    assert np.arctan2(state.vy[0], state.vx[0]) == pytest.approx(sideslip, rel=0.05)


def test_load_transfer_conserves_weight_and_loads_the_outer_and_rear_wheels():
    loads = normal_loads(KANON, GEOMETRY, np.array([0.0, 3.0, 0.0]), np.array([0.0, 0.0, 4.0]))
    np.testing.assert_allclose(loads.sum(axis=1), KANON.mass * G)
    assert loads[0, 0] == pytest.approx(KANON.mass * G * KANON.l_rear / KANON.wheelbase / 2)
    assert loads[1, 2:].sum() > loads[0, 2:].sum()  # accelerating: load to the rear
    assert loads[2, 1] > loads[2, 0] and loads[2, 3] > loads[2, 2]  # turning left: load to the right


@pytest.mark.parametrize("model", ["lambda_method", "brush"])
def test_tire_forces_stay_inside_each_friction_circle(model):
    """Full torque and full steering on μ = 0.4: |F| ≤ μmax N at every wheel and substep."""
    state = PlanarState.rolling(1, 6.0)
    mu = 0.4
    for k in range(300):
        torque = np.full((1, 4), (1.0 if k < 150 else -1.0) * 500.0)
        record = planar_step(
            model, KANON, GEOMETRY, SteeringParams(), state, tire(1, mu), torque, np.array([0.35]), 1e-3, 1
        )
        assert np.all(np.hypot(record.fx, record.fy) <= mu * (1 + 1e-9))
        assert np.all(np.isfinite([state.vx, state.vy, state.yaw_rate]))


def test_steering_follows_its_command_at_the_rate_limit_within_its_range():
    steering = SteeringParams(angle_max=0.35, rate_max=1.0)
    state = PlanarState.rolling(1, 5.0)
    planar_step("brush", KANON, GEOMETRY, steering, state, tire(1), cruise_torque(5.0), np.array([1.0]), 1e-3, 100)
    assert state.steer[0] == pytest.approx(0.1)
    for _ in range(10):
        planar_step("brush", KANON, GEOMETRY, steering, state, tire(1), cruise_torque(5.0), np.array([1.0]), 1e-3, 100)
    assert state.steer[0] == pytest.approx(0.35)


@pytest.mark.parametrize("model", TIRE_MODELS)
def test_steady_cornering_start_balances_forces_and_holds_its_turn(model):
    """The Newton solve for a steady turn (r = V/R, free-rolling wheels): simulated with the
    drag balanced and the steering held, the car keeps its yaw rate and radius."""
    speed, radius = np.array([6.0, 5.0]), np.array([15.0, -12.0])
    state = steady_cornering(model, KANON, GEOMETRY, tire(2, 0.4), speed, 1.0 / radius)
    steady = PlanarState(*(np.copy(v) for v in vars(state).values()))
    steady.ax, steady.ay = -steady.yaw_rate * steady.vy, steady.yaw_rate * steady.vx
    lateral, yaw, _ = _cornering_residual(model, KANON, GEOMETRY, tire(2, 0.4), steady)
    assert np.all(np.abs(lateral) < 1e-9) and np.all(np.abs(yaw) < 1e-9)
    assert state.yaw_rate == pytest.approx(speed / radius)
    assert state.ay == pytest.approx(state.yaw_rate * state.vx)
    assert np.hypot(state.vx, state.vy) == pytest.approx(speed)
    assert np.all(state.heading == -np.arctan2(state.vy, state.vx))
    steer = state.steer.copy()
    for _ in range(50):  # 0.5 s
        hold = np.repeat([[(KANON.drag_a + KANON.drag_c * 36) / 4 * KANON.wheel_radius]], 2, axis=0)
        planar_step(model, KANON, GEOMETRY, SteeringParams(), state, tire(2, 0.4), hold, steer, 1e-3, 10)
    speed_now = np.hypot(state.vx, state.vy)
    np.testing.assert_allclose(state.yaw_rate / (speed_now / radius), 1.0, atol=0.03)


def test_a_turn_beyond_the_tires_has_no_steady_start():
    with pytest.raises(ValueError, match="no steady turn"):
        steady_cornering(
            "brush", KANON, GEOMETRY, tire(1, 0.3), np.array([8.0]), np.array([1 / 15.0])
        )  # V²/R = 1.45 μg


def test_motor_torque_is_power_limited_at_speed():
    """At 30 m/s (ω = 99 rad/s at the step's start, where the limit is evaluated) the 20 kW
    front motors give at most 201 N m of their 500, the 25 kW rear ones 252 N m."""
    state = PlanarState.rolling(1, 30.0)
    torque = np.full((1, 4), 1000.0)
    planar_step("brush", KANON, GEOMETRY, SteeringParams(), state, tire(1), torque, np.zeros(1), 1e-3, 200)
    omega = 30.0 / KANON.wheel_radius
    assert state.motor_torque[0, 0] == pytest.approx(20e3 / omega, rel=1e-3)
    assert state.motor_torque[0, 2] == pytest.approx(25e3 / omega, rel=1e-3)
