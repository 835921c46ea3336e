"""chassis/Traction-v0: API contracts, vectorisation, validation, robustness (docs/design.md#task-contract)."""

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from envs.core.roads.surfaces import SURFACES
from envs.traction import METRICS, TractionEnv, TractionVectorEnv

ENV_ID = "chassis/Traction-v0"


def test_registration_forms_and_vector_modes():
    assert isinstance(gym.make("envs:chassis/Traction-v0").unwrapped, TractionEnv)
    native = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(native, TractionVectorEnv)
    for mode, kwargs in (("sync", {}), ("async", {}), ("async", {"context": "spawn"})):  # spawn: fresh interpreters
        vec = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode=mode, vector_kwargs=kwargs)
        obs, _ = vec.reset(seed=0)
        obs2, reward, *_ = vec.step(np.ones((2, 2)))
        assert obs.shape == obs2.shape == (2, 8) and np.all(np.isfinite(reward))
        vec.close()


def test_reset_seed_determines_the_episode():
    env = gym.make(ENV_ID, speed_noise_std=0.1)

    def episode(seed):
        obs, _ = env.reset(seed=seed)
        trace = [obs]
        for _ in range(50):
            trace.append(env.step(np.array([0.7, 0.4]))[0])
        return np.stack(trace)

    np.testing.assert_array_equal(episode(5), episode(5))
    assert not np.array_equal(episode(5), episode(6))


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"surfce": "snow"}, "surfce"),
        ({"scenario": "tab99"}, "scenario"),
        ({"surface": "lava"}, "surface"),
        ({"v_initial": -3.0}, "v_initial"),
        ({"duration": float("nan")}, "duration"),
        ({"drive": "awd"}, "drive"),
        ({"friction_map": [(10, 5, 0.2)]}, "friction_map"),
        ({"policy_frequency": 300}, "simulation_frequency"),
        ({"vehicle_params": {"masss": 3}}, "masss"),
        ({"vehicle_params": {"mass": 0}}, "mass"),
        ({"vehicle_params": {"wheel_radius": -0.3}}, "wheel_radius"),
        ({"vehicle_params": {"mass": "heavy"}}, "mass"),
        ({"vehicle_params": {"wheel_inertia": (1.0,)}}, "wheel_inertia"),
        ({"vehicle_params": {"driven": (False, False)}}, "driven"),
        ({"speed_window": (10.0, 15.0), "v_initial": 16.0}, "v_initial"),
        ({"duration": 0.01, "policy_frequency": 10, "simulation_frequency": 100}, "duration"),
        ({"surface": ["snow", "ice"], "surface_weights": [1.0]}, "surface_weights"),
    ],
)
def test_invalid_kwargs_raise_value_error_naming_the_key(kwargs, key):
    with pytest.raises(ValueError, match=key):
        gym.make(ENV_ID, **kwargs)


@pytest.mark.parametrize("bad", [np.array([np.nan, 0.0]), np.array([0.0, np.inf])])
def test_nan_and_inf_actions_raise(bad):
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN or inf"):
        env.step(bad)
    vec = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="NaN or inf"):
        vec.step(np.stack([bad, bad]))


def test_out_of_range_actions_are_clipped():
    env_a, env_b = gym.make(ENV_ID), gym.make(ENV_ID)
    env_a.reset(seed=1)
    env_b.reset(seed=1)
    for _ in range(20):
        obs_a = env_a.step(np.array([5.0, -7.0]))[0]
        obs_b = env_b.step(np.array([1.0, -1.0]))[0]
    np.testing.assert_array_equal(obs_a, obs_b)


def test_fwd_layout_observation_and_metrics():
    env = gym.make(ENV_ID, scenario="tab15")
    obs, _ = env.reset(seed=0)
    assert env.action_space.shape == (1,) and obs.shape == (5,)
    assert obs[0] == pytest.approx(10.0 / 20.0)
    for _ in range(2500):
        obs, reward, terminated, truncated, info = env.step(np.array([1.0]))
        if truncated:
            break
    metrics = info["episode_metrics"]
    assert set(metrics) == set(METRICS)
    assert 2.5 < metrics["mean_accel"] < 4.5 and 1.0 < metrics["time_to_target"] < 2.0
    assert 0.0 < metrics["limit_ratio"] <= 1.0


def test_friction_patch_reaches_the_front_axle_first():
    env = gym.make(ENV_ID, surface="dry_asphalt", friction_map=[(2.0, 50.0, "ice")], v_initial=3.0)
    env.reset(seed=0)
    for _ in range(300):
        _, _, _, _, info = env.step(np.array([0.2, 0.2]))
        front, rear = info["oracle_slip_peak"]
        if front != rear:
            assert front == pytest.approx(SURFACES["ice"].slip_peak)
            assert rear == pytest.approx(SURFACES["dry_asphalt"].slip_peak)
            return
    pytest.fail("the patch never separated the axles")


def test_render_rgb_array():
    env = gym.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.ones(2))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 10  # not a blank frame


SURFACE_NAMES = sorted(SURFACES)


@settings(max_examples=25, deadline=None)
@given(
    vehicle=st.sampled_from(["fpev2_kanon", "e_runner"]),
    surface=st.sampled_from(SURFACE_NAMES),
    patch=st.sampled_from(SURFACE_NAMES),
    v0=st.sampled_from([0.0, 0.05, 3.0, 25.0, 34.0]),  # the FPEV2-Kanon's motors fade out at 35 m/s
    seed=st.integers(0, 2**31),
)
def test_no_nan_or_inf_under_random_bounded_actions(vehicle, surface, patch, v0, seed):
    env = TractionVectorEnv(
        num_envs=4, vehicle=vehicle, surface=surface, friction_map=[(1.0, 4.0, patch)], v_initial=v0, duration=0.6
    )
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for step in range(300):
        action = (
            rng.choice([-1.0, 1.0], size=(4, env.task.n_axles))
            if step % 50 < 25
            else rng.uniform(-1, 1, (4, env.task.n_axles))
        )
        obs, reward, _, truncated, info = env.step(action)
        state = env.task.state
        for array in (obs, reward, state.speed, state.position, state.wheel_speed, state.motor_torque):
            assert np.all(np.isfinite(array))
        if truncated.any():
            for key in ("mean_accel", "traction_efficiency", "peak_slip", "oracle_mean_accel"):
                assert np.all(np.isfinite(info["final_info"]["episode_metrics"][key]))


def test_unseeded_resets_draw_fresh_episodes():
    a = gym.make_vec(ENV_ID, num_envs=4, vectorization_mode="vector_entry_point")
    b = gym.make_vec(ENV_ID, num_envs=4, vectorization_mode="vector_entry_point")
    obs_a, obs_b = a.reset()[0], b.reset()[0]
    assert np.all(np.isfinite(obs_a)) and not np.array_equal(obs_a, obs_b)  # OS entropy, not seed 0
    assert not np.array_equal(obs_a, a.reset()[0])  # a later reset continues the streams


def test_cars_that_cannot_drive_their_scenario_are_refused():
    with pytest.raises(ValueError, match="cannot move at 40 m/s.*v_initial"):  # above the motors' top speed
        gym.make(ENV_ID, v_initial=40.0)
    with pytest.raises(ValueError, match="cannot move"):
        gym.make(ENV_ID, vehicle_params={"motor_torque_max": (50.0, 50.0), "drag_c": 5.0}, v_initial=(2.0, 20.0))
    with pytest.raises(ValueError, match="drag_a.*mass.*rolling-resistance coefficient"):
        gym.make(ENV_ID, vehicle_params={"mass": 100.0})  # the preset's 109 N rolling resistance on 100 kg


@settings(max_examples=15, deadline=None)
@given(
    mass=st.sampled_from([100.0, 847.0, 5000.0]),
    inertia=st.sampled_from([(0.1, 0.1), (10.0, 10.0)]),
    torque=st.sampled_from([(50.0, 50.0), (5000.0, 5000.0)]),
    cg_height=st.sampled_from([0.1, 1.5]),
    radius=st.sampled_from([0.15, 0.6]),
    seed=st.integers(0, 2**31),
)
def test_no_nan_at_vehicle_parameter_edges(mass, inertia, torque, cg_height, radius, seed):
    params = dict(mass=mass, wheel_inertia=inertia, motor_torque_max=torque, cg_height=cg_height, wheel_radius=radius)
    params["drag_a"] = 0.013 * mass * 9.81  # the preset's rolling resistance coefficient, scaled with the mass
    try:
        env = TractionVectorEnv(
            num_envs=4, vehicle_params=params, surface=["dry_cobblestone", "ice"], duration=0.4, v_initial=(0.0, 30.0)
        )
    except ValueError as err:  # weak motors on big wheels: refused, never run to NaN
        assert "cannot move" in str(err)
        return
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(200):
        obs, reward, _, _, _ = env.step(rng.choice([-1.0, 1.0], size=(4, 2)))
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(reward))
        assert np.all(np.isfinite(env.task.state.wheel_speed)) and np.all(np.isfinite(env.task.state.speed))
