"""chassis/Cornering-v0: API contracts, steady start, section metrics, oracle, rendering,
vectorisation, validation."""

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agents.evaluation import rollout
from baselines import make_baseline
from envs.core.limits.cornering import arc_limit
from envs.core.tires.combined_slip import TIRE_MODELS
from envs.cornering import ARC, METRICS, CorneringEnv, CorneringVectorEnv
from envs.render.cornering import _patch_colour

ENV_ID = "chassis/Cornering-v0"


def test_registration_spaces_and_vector_modes():
    assert isinstance(gym.make("envs:chassis/Cornering-v0").unwrapped, CorneringEnv)
    vec = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    assert isinstance(vec, CorneringVectorEnv)
    assert vec.single_action_space.shape == (5,) and vec.single_observation_space.shape == (31,)
    assert gym.make(ENV_ID, preview_distances=(0.0, 5.0)).observation_space.shape == (28,)
    for mode in ("sync", "async"):
        other = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode=mode)
        np.testing.assert_array_equal(other.reset(seed=3)[0], vec.reset(seed=3)[0])
        other.close()


def drive(env, controller_name="lambda_method", seed=0, steps=None):
    """Run one episode of a single env under a baseline; (total reward, per-step infos)."""
    obs, info = env.reset(seed=seed)
    controller = make_baseline(ENV_ID, controller_name, env.unwrapped)
    controller.reset(1)
    total, infos = 0.0, []
    for _ in range(steps or 10**6):
        action = controller.act(obs[None], {k: np.array([v]) for k, v in info.items()})[0]
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        infos.append(info)
        if terminated or truncated:
            break
    return total, infos


def test_rgb_and_human_frames_show_the_track_car_and_tires():
    env = gym.make(ENV_ID, scenario="braking", mu_exit=0.9, render_mode="rgb_array")
    drive(env, steps=200)
    frame = env.render()
    assert frame.shape == (420, 640, 3) and frame.dtype == np.uint8
    colours = {tuple(int(v) for v in c) for c in frame.reshape(-1, 3)}
    assert _patch_colour(0.35) in colours and _patch_colour(0.9) in colours  # both friction patches
    assert (250, 120, 40) in colours and frame.std() > 20  # the travelled path
    human = gym.make(ENV_ID, render_mode="human")
    human.reset(seed=0)
    assert human.render() is None
    human.close()
    with pytest.raises(ValueError, match="render_mode"):
        gym.make(ENV_ID, render_mode="ansi")


@pytest.mark.parametrize("model", TIRE_MODELS)
def test_the_car_starts_in_steady_cornering_at_the_arc_entry(model):
    env = CorneringEnv(scenario="traction", tire_model=model)
    obs, _ = env.reset(seed=0)
    task = env.unwrapped.task
    assert task.s[0] == pytest.approx(task.arc_start[0]) and abs(task.lateral[0]) < 1e-9
    assert task.speed[0] == pytest.approx(6.0) and task.state.yaw_rate[0] == pytest.approx(6.0 / 15.0)
    assert task.state.ay[0] == pytest.approx(6.0 * 0.4, rel=0.01)  # V²/R, body frame
    # Free-rolling wheels, no drive: the lateral balance holds, only drag slows the car. A
    # kinematic start (δ = L/R, zero rear slip) drifts 9.5 mm in these 0.1 s, the solved one 0.1 mm.
    for _ in range(50):
        obs, *_ = env.step(np.r_[np.zeros(4), obs[7]])
    assert abs(task.lateral[0]) < 1e-3 and abs(task.state.yaw_rate[0] - task.speed[0] / 15.0) < 0.01


def test_reward_components_and_section_metrics():
    env = CorneringEnv(scenario="traction", tire_model="lambda_method")
    total, infos = drive(env)
    task = env.unwrapped.task
    parts = ("reward_progress", "reward_accel", "reward_lateral", "reward_off_road", "reward_off_path")
    sums = {p: sum(i[p] for i in infos) for p in parts}
    assert total == pytest.approx(sum(sums.values()))
    m = infos[-1]["episode_metrics"]
    assert set(m) == set(METRICS) and m["completed"] == 1.0 and m["off_road"] == 0.0 and m["on_path"] == 1.0
    # Progress sums to 1 − section time / cruise time (up to the last step's overshoot).
    cruise = task.track.length[0, ARC] / 6.0
    assert sums["reward_progress"] == pytest.approx(1.0 - m["section_time"] / cruise, abs=0.01)
    assert sums["reward_accel"] == pytest.approx((task.speed[0] - 6.0) / 6.0, abs=1e-9)
    assert m["section_distance"] == pytest.approx(task.track.length[0, ARC], abs=1e-6)
    assert m["mean_long_accel"] == pytest.approx((m["exit_speed"] - 6.0) / m["section_time"])
    assert m["limit_ratio"] == pytest.approx(m["mean_long_accel"] / m["oracle_mean_long_accel"])
    assert 0.9 < m["mean_workload"] <= 1.0 + 1e-9 and m["min_workload"] <= m["mean_workload"]


def test_oracle_is_the_friction_circle_limit_on_the_arc():
    env = CorneringEnv(scenario="braking")
    env.reset(seed=0)
    m = env.unwrapped.task
    vehicle = m.car
    resistance = tuple(value / vehicle.mass for value in vehicle.drag)
    arc = (np.array([6.0]), np.array([15.0]), np.array([0.35]), np.array([15.0 * np.pi / 6]), np.array([True]))
    limit = arc_limit(*arc, resistance, 0.5, 1e-5)
    assert m.oracle["section_time"][0] == pytest.approx(limit["section_time"][0], rel=1e-4)
    assert m.oracle["mean_long_accel"][0] == pytest.approx(limit["mean_long_accel"][0], rel=1e-4)


def test_braking_ends_at_the_stop_speed_with_an_interpolated_end():
    env = CorneringEnv(scenario="braking", tire_model="brush")
    _, infos = drive(env, "conventional")
    m = infos[-1]["episode_metrics"]
    assert m["completed"] == 1.0 and m["exit_speed"] == pytest.approx(0.5, abs=1e-9)
    assert 0 < m["section_distance"] < env.unwrapped.task.track.length[0, ARC]
    assert 0.97 < m["limit_ratio"] < 1.01 and m["mean_long_accel"] > 3.0


def test_leaving_the_lane_terminates_with_a_penalty_and_scores_zero():
    env = CorneringEnv(scenario="traction", arc_angle_deg=90.0)
    env.reset(seed=0)
    for _ in range(5000):
        _, reward, terminated, truncated, info = env.step(np.array([0.6, 0.6, 0.6, 0.6, -1.0]))  # steer out of the turn
        if terminated or truncated:
            break
    assert terminated and info["reward_off_road"] == -2.0
    m = info["episode_metrics"]
    assert m["off_road"] == 1.0 and m["completed"] == 0.0 and m["limit_ratio"] == 0.0 and m["max_lateral_error"] > 2.0


def test_wheels_see_the_friction_of_the_segment_under_them():
    """The exit straight's μmax reaches the front wheels before the rear ones."""
    env = CorneringEnv(scenario="traction", mu_exit=0.9, arc_angle_deg=10.0, exit_length=30.0)
    obs, _ = env.reset(seed=0)
    task = env.unwrapped.task
    seen = []
    for _ in range(200):
        obs, _, terminated, truncated, _ = env.step(np.r_[np.full(4, 0.05), obs[7]])
        seen.append(task.tire.mu_max[0].copy())
        if terminated or truncated:
            break
    seen = np.array(seen)
    assert seen[0].max() == pytest.approx(0.35)
    front_first = np.flatnonzero(seen[:, 0] > 0.5)
    rear_first = np.flatnonzero(seen[:, 2] > 0.5)
    assert front_first.size and (rear_first.size == 0 or front_first[0] < rear_first[0])


@pytest.mark.parametrize("model", TIRE_MODELS)
def test_forces_stay_on_or_inside_the_friction_circle(model):
    """|F| ≤ μmax N at every substep (policy = simulation rate: one substep per step), under
    bang-bang torques and steering. The combined Magic Formula's weighting functions alone
    would exceed the circle by up to 4.7 % (φ = 0.8); the tire library caps it there
    (`magic_formula_forces`), so it holds for all three models."""
    env = CorneringEnv(
        scenario="default", tire_model=model, policy_frequency=1000, simulation_frequency=1000, duration=1.5
    )
    task = env.unwrapped.task
    rng = np.random.default_rng(0)
    worst = 0.0
    for seed in range(4):
        env.reset(seed=seed)
        for _ in range(1500):
            _, _, terminated, truncated, _ = env.step(rng.choice([-1.0, 1.0], 5))
            r = task.last_record
            worst = max(worst, float((np.hypot(r.fx, r.fy) / task.tire.mu_max).max()))
            if terminated or truncated:
                break
    assert 0.99 < worst <= 1.0 + 1e-9


def test_integration_at_the_default_rate_matches_a_fine_reference():
    """1 kHz physics against 4 kHz under the same controllers: section metrics within 1 %."""
    for scenario in ("traction", "braking"):
        for name in ("conventional", "lambda_method"):
            results = []
            for sim in (1000, 4000):
                vec = gym.make_vec(
                    ENV_ID,
                    num_envs=2,
                    vectorization_mode="vector_entry_point",
                    scenario=scenario,
                    tire_model="magic_formula",
                    simulation_frequency=sim,
                )
                results.append(rollout(vec, make_baseline(ENV_ID, name, vec), seed=2).metrics)
            coarse, fine = results
            for key in ("mean_long_accel", "mean_workload"):
                np.testing.assert_allclose(coarse[key], fine[key], rtol=0.01)


def steering_errors(column, amplitude=0.02):
    """Reference − road-wheel angle [rad] under a slow 0.5 Hz steering sine on a
    near-straight, high-μ road, where the column's stick-slip friction dominates."""
    env = CorneringEnv(
        scenario="traction",
        steering_column=column,
        radius=400.0,
        arc_angle_deg=10.0,
        mu_max=1.0,
        duration=4.0,
        lane_width=20.0,
    )
    env.reset(seed=0)
    state = env.unwrapped.task.state
    errors = []
    for k in range(2000):
        env.step(np.array([0.0, 0.0, 0.0, 0.0, amplitude * np.sin(np.pi * k * 0.002)]))
        errors.append(state.steer_reference[0] - state.steer[0])
    return np.array(errors)


def test_adaptive_friction_compensation_steers_a_stick_slip_column_better_than_pid():
    """Jeon-2000's adaptive law as the EPS servo: on a LuGre column (F_c 3, F_s 4.5 N m) the
    PID tracks a ±7 mrad sine with 2.7 mrad RMS error (stick-slip at each reversal), the
    adaptive law with 1.5 mrad; the ideal actuator follows exactly."""
    assert np.all(steering_errors(None) == 0.0)
    pid, adaptive = (np.sqrt(np.mean(steering_errors(c) ** 2)) for c in ("pid", "adaptive"))
    assert 1e-3 < pid and adaptive < 0.7 * pid


def test_the_steering_column_stops_at_its_range():
    env = CorneringEnv(scenario="traction", steering_column="pid", lane_width=50.0)
    env.reset(seed=0)
    state = env.unwrapped.task.state
    for _ in range(400):
        env.step(np.array([0.0, 0.0, 0.0, 0.0, 1.0]))
        assert state.steer[0] <= 0.35
    assert state.steer[0] == pytest.approx(0.35, abs=1e-3)


def test_invalid_input_is_rejected_with_a_clear_message():
    for kwargs, words in (
        ({"tire_model": "pacejka"}, "tire_model"),
        ({"scenario": "drift"}, "scenario"),
        ({"radius": 1.0}, "radius"),
        ({"radius": 5.0, "entry_speed": 2.0, "mu_max": 0.5}, "steering"),
        ({"radius": 12.0, "entry_speed": 2.3, "mu_max": 0.05}, "along the path"),
        ({"entry_speed": 12.0}, "entry_speed"),
        ({"mu_max": (0.5, 0.3)}, "mu_max"),
        ({"preview_distances": (5.0, 1.0)}, "preview_distances"),
        ({"simulation_frequency": 250, "policy_frequency": 250}, "simulation_frequency"),
        ({"simulation_frequency": 1200}, "simulation_frequency"),
        ({"stop_speed": 4.5}, "stop_speed"),
        ({"steering_column": "lqr"}, "steering_column"),
        ({"friction": 3}, "unknown"),
    ):
        with pytest.raises(ValueError, match=words):
            CorneringEnv(**kwargs)
    env = CorneringEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([0.0, np.nan, 0.0, 0.0, 0.0]))


@settings(max_examples=12, deadline=None)
@given(
    model=st.sampled_from(TIRE_MODELS),
    vehicle=st.sampled_from(["fpev2_kanon", "e_runner"]),
    column=st.sampled_from([None, "pid", "adaptive"]),
    edge=st.sampled_from(["low", "high"]),
    seed=st.integers(0, 2**31),
)
def test_no_nan_at_the_parameter_edges(model, vehicle, column, edge, seed):
    low = edge == "low"
    kwargs = dict(
        tire_model=model,
        vehicle=vehicle,
        steering_column=column,
        radius=10.0 if low else 500.0,
        mu_max=0.05 if low else 2.0,
        entry_speed=1.0 if low else 30.0,
        arc_angle_deg=5.0 if low else 180.0,
        lambda_p0=0.02 if low else 0.5,
        duration=0.6,
    )
    env = CorneringEnv(**kwargs)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    task = env.unwrapped.task
    for _ in range(300):
        obs, reward, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 5))
        state = np.concatenate([np.ravel(v) for v in vars(task.state).values()])
        assert np.all(np.isfinite(obs)) and np.isfinite(reward) and np.all(np.isfinite(state))
        if terminated or truncated:
            env.reset()


def test_a_car_without_a_steady_turn_is_refused_at_construction_naming_its_keys():
    params = {"cg_height": 1.5, "l_rear": 0.3, "l_front": 3.0, "track_rear": 0.5, "drag_a": 83.0}
    with pytest.raises(ValueError, match="vehicle_params.*no steady turn") as err:
        gym.make("chassis/Cornering-v0", vehicle_params=params, tire_model="brush")
    assert "steady_cornering:" not in str(err.value) and "\n" not in str(err.value)


def test_leaving_the_path_band_costs_the_off_path_penalty_once():
    """The `traction` corner at a fixed slip runs wide past the 0.2 m band (the conventional baseline's
    line): the penalty comes once, on the step the lateral error first exceeds it, and the section scores 0."""
    for penalty in (0.0, 1.5):
        env = CorneringEnv(scenario="traction", off_path_penalty=penalty)
        obs, _ = env.reset(seed=0)
        controller = make_baseline(ENV_ID, "conventional", env.unwrapped)
        controller.reset(1)
        lateral, rewards, done = [], [], False
        while not done:
            obs, _, terminated, truncated, info = env.step(controller.act(obs[None], {})[0])
            lateral.append(abs(env.unwrapped.task.lateral[0]))
            rewards.append(info["reward_off_path"])
            done = terminated or truncated
        assert info["episode_metrics"]["on_path"] == 0.0 and info["episode_metrics"]["limit_ratio"] == 0.0
        first = int(np.argmax(np.array(lateral) > 0.2))
        expected = np.zeros(len(rewards))
        expected[first] = -penalty
        np.testing.assert_array_equal(rewards, expected)
        assert first > 0 and sum(np.array(lateral) > 0.2) > 1  # wide for more than the one step charged


def test_the_farthest_preview_point_never_sees_a_default_arc_but_sees_a_test_arc():
    """The car starts at the arc entry and `default`'s arcs are at most 20 m · 30° = 10.5 m long, so the 12 m
    preview point only ever sees the exit straight there; `test`'s arcs (up to 15.7 m) reach it. An agent trained
    on `default` never saw that entry move (agents.sb3.CONSTANT_INPUT_SPREAD)."""
    farthest = {}
    for scenario in ("default", "test"):
        env = gym.make_vec(
            "chassis/Cornering-v0",
            num_envs=32,
            vectorization_mode="vector_entry_point",
            scenario=scenario,
            action_mode="slip_target_path_following",
        )
        column = env.observation_layout.slice("curvature_preview").stop - 1
        assert env.config["preview_distances"][-1] == 12.0
        obs, _ = env.reset(seed=0)
        seen, done = [obs[:, column]], np.zeros(32, dtype=bool)
        while not done.all():
            obs, _, terminated, truncated, _ = env.step(np.zeros((32, 4)))
            seen.append(obs[~done, column])
            done |= terminated | truncated
        farthest[scenario] = np.abs(np.concatenate(seen)).max()
    assert farthest["default"] == 0.0
    assert farthest["test"] > 0.3  # curvature 1/30–1/20 m⁻¹ over CURVATURE_SCALE 0.1
