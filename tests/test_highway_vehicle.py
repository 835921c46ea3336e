"""The highway-env Vehicle on the planar model (Cornering-v0's physics)."""

import numpy as np
import pytest
from highway_env.road.road import Road

from envs.core.roads.track import build_track
from envs.highway.track import road_network
from envs.highway.vehicle import CombinedSlipVehicle

TRACK = build_track(np.array([[40.0, 15.0 * np.pi / 2]]), np.array([[0.0, 1 / 15.0]]), np.array([[1.0, 1.0]]))


def test_acceleration_requests_are_met_on_grip_and_lanes_are_tracked():
    road = Road(network=road_network(TRACK))
    car = CombinedSlipVehicle(road, np.array([0.0, 0.0]), heading=0.0, speed=6.0, tire_model="brush")
    road.vehicles.append(car)
    for _ in range(20):  # 2 s at +1 m/s² in highway-env steps of 0.1 s
        car.act({"steering": 0.0, "acceleration": 1.0})
        road.step(0.1)
    assert car.speed == pytest.approx(8.0, rel=0.02)
    assert car.position[0] == pytest.approx(6.0 * 2 + 0.5 * 2**2, rel=0.02)
    assert car.lane_index[:2] == ("s0", "s1")


def test_the_tires_limit_what_is_asked_on_low_friction():
    """The same request on μ = 0.05: the drive torque exceeds the grip, the wheels spin up,
    and the car gains only what the friction allows (≈ μ g)."""
    road = Road(network=road_network(TRACK))
    car = CombinedSlipVehicle(road, np.array([0.0, 0.0]), speed=6.0, tire_model="magic_formula", mu_max=0.05)
    for _ in range(10):
        car.act({"steering": 0.0, "acceleration": 2.0})
        car.step(0.1)
    assert car.speed - 6.0 < 0.05 * 9.81 * 1.0 * 1.05
    assert car.planar.wheel_speed[0].mean() > car.speed + 1.0


def test_steering_turns_the_car_into_the_arc():
    road = Road(network=road_network(TRACK))
    car = CombinedSlipVehicle(road, np.array([0.0, 0.0]), speed=6.0)
    for _ in range(20):
        car.act({"steering": 0.1, "acceleration": 0.0})
        car.step(0.1)
    assert car.heading > 0.5 and car.position[1] > 1.0
    with pytest.raises(ValueError, match="tire_model"):
        CombinedSlipVehicle(road, np.array([0.0, 0.0]), tire_model="pacejka")


def test_highway_env_racetrack_runs_with_the_combined_slip_vehicle():
    """A highway-env scenario driven with our physics: racetrack's controlled vehicle swapped
    for a CombinedSlipVehicle at the same pose; its ContinuousAction steering reaches it."""
    import gymnasium as gym
    import highway_env  # noqa: F401  (registers racetrack)

    env = gym.make("racetrack-v0", config={"other_vehicles": 0})
    env.reset(seed=0)
    world = env.unwrapped
    old = world.vehicle
    car = CombinedSlipVehicle(world.road, old.position.copy(), old.heading, old.speed)
    world.road.vehicles[world.road.vehicles.index(old)] = car
    world.controlled_vehicles = [car]
    start = car.position.copy()
    for _ in range(5):
        env.step(np.array([0.3]))
    assert car.action["steering"] != 0.0 and car.planar.steer[0] > 0.0
    assert np.linalg.norm(car.position - start) > 5.0 and np.isfinite(car.speed)
