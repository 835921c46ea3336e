"""Longitudinal EV core (docs/design.md#longitudinal-car): load transfer, resistance, motors, integration accuracy."""

import gymnasium as gym
import numpy as np
import pytest

from agents.evaluation import rollout
from baselines.slip_control import FullThrottle, SlipRatioControl
from envs.core.roads.surfaces import SURFACES, RoadBatch
from envs.core.tires.wheel import motor_torque_limit
from envs.core.vehicles import longitudinal as lon
from envs.core.vehicles.presets import E_RUNNER, FPEV2_KANON
from envs.traction import ORACLE_DT

KANON = lon.VehicleArrays.from_params(FPEV2_KANON)


def test_driving_resistance_eq_3_5():
    speed = np.array([0.0, 5.0, -5.0, 10.0])
    expected = np.array([0.0, 109 + 0.602 * 25, -(109 + 0.602 * 25), 109 + 60.2])
    np.testing.assert_allclose(lon.driving_resistance(speed, KANON.drag), expected)


def test_load_transfer_eqs_4_4_and_4_5():
    speed = np.array([5.0])
    resistance = lon.driving_resistance(speed, KANON.drag)
    total = np.array([3000.0])
    loads = lon.normal_loads(total, speed, resistance, KANON)[0]
    m, g, wheelbase = FPEV2_KANON.mass, 9.81, FPEV2_KANON.wheelbase
    transfer = FPEV2_KANON.cg_height / wheelbase * (total[0] - resistance[0])
    assert loads[0] == pytest.approx(0.5 * (FPEV2_KANON.l_rear / wheelbase * m * g - transfer))
    assert loads[1] == pytest.approx(0.5 * (FPEV2_KANON.l_front / wheelbase * m * g + transfer))
    assert 2 * loads.sum() == pytest.approx(m * g)  # transfer moves load, it does not create it


def test_consistent_loads_solve_the_fixed_point():
    mu = np.array([[0.8, 0.6], [-0.5, 0.3], [1.1, 1.1]])
    speed = np.array([3.0, 10.0, 20.0])
    resistance = lon.driving_resistance(speed, KANON.drag)
    loads = lon.consistent_normal_loads(mu, speed, resistance, KANON)
    total = 2 * (mu * loads).sum(axis=1)
    np.testing.assert_allclose(loads, lon.normal_loads(total, speed, resistance, KANON), rtol=1e-12)


def test_motor_limits_torque_power_speed():
    omega = np.array([[10.0, 10.0], [60.0, 60.0], [200.0, 200.0]])
    limit = motor_torque_limit(omega, KANON)
    np.testing.assert_allclose(limit[0], [500.0, 530.0])  # torque-limited at low speed
    np.testing.assert_allclose(limit[1], [20e3 / 60.0, 25e3 / 60.0])  # power-limited
    np.testing.assert_allclose(limit[2], [0.0, 0.0])  # beyond the maximum speed


def _road(surfaces, patch=None):
    road = RoadBatch.zeros(len(surfaces), patches=1)
    for i, name in enumerate(surfaces):
        road.set_row(i, SURFACES[name], [patch] if patch else [])
    road.refresh_families()
    return road


def test_wheel_alone_reaches_steady_state_without_drift():
    state = lon.LongitudinalState.zeros(1)
    state.set_rolling(np.array([0]), np.array([10.0]), KANON.radius)
    road = _road(["dry_asphalt"])
    for _ in range(500):
        record = lon.step(KANON, state, np.zeros((1, 2)), road, 0.002, 1)
    # Coasting: the driving resistance decelerates the car and its four rolling wheels.
    effective_mass = FPEV2_KANON.mass + 2 * sum(j / FPEV2_KANON.wheel_radius**2 for j in FPEV2_KANON.wheel_inertia)
    resistance = lon.driving_resistance(state.speed, KANON.drag)[0]
    assert record.mean_accel[0] == pytest.approx(-resistance / effective_mass, rel=0.01)
    assert abs(record.slip).max() < 1e-3


@pytest.mark.parametrize("controller", [FullThrottle, SlipRatioControl])
def test_default_substep_is_accurate(controller):
    """The default 2 ms semi-implicit step against a 0.04 ms reference, same 500 Hz control."""
    results = {}
    for sim in (500, 25000):
        env = gym.make_vec(
            "chassis/Traction-v0", num_envs=24, vectorization_mode="vector_entry_point", simulation_frequency=sim
        )
        results[sim] = rollout(env, controller(env), seed=7).metrics["mean_accel"]
    error = np.abs(results[500] / results[25000] - 1.0)
    assert error.max() < 0.015
    assert error.mean() < 0.005


def test_oracle_rollout_step_is_accurate():
    v = lon.VehicleArrays.from_params(E_RUNNER)
    road = _road(["wet_asphalt", "snow", "dry_asphalt"], patch=(5.0, 12.0, SURFACES["ice"]))

    def run(dt, duration=3.0):
        ideal = lon.IdealState(np.zeros(3), np.full(3, 3.0), np.zeros(3))
        for _ in range(int(round(duration / dt))):
            lon.ideal_step(ideal, road, v, dt)
        return ideal.speed

    gain, reference = run(ORACLE_DT) - 3.0, run(0.0005) - 3.0  # speed gained ∝ mean acceleration
    np.testing.assert_allclose(gain, reference, rtol=3e-3)


def test_no_baseline_beats_the_physical_limit():
    env = gym.make_vec("chassis/Traction-v0", num_envs=48, vectorization_mode="vector_entry_point")
    for controller in (FullThrottle(env), SlipRatioControl(env)):
        ratio = rollout(env, controller, seed=3).metrics["limit_ratio"]
        assert ratio.max() <= 1.005
