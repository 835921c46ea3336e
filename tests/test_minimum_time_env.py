"""chassis/MinimumTime-v0: API contracts, oracle, episode ends, vectorisation, validation."""

import inspect

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from envs.core.constants import GRAVITY
from envs.core.limits.minimum_time import braking_limit_curve
from envs.core.roads.surfaces import road_from_segments
from envs.core.vehicles.longitudinal import VehicleArrays, driving_resistance
from envs.minimum_time import METRICS, OBSERVATION, PREVIEW_DISTANCES, MinimumTimeEnv, MinimumTimeVectorEnv

ENV_ID = "chassis/MinimumTime-v0"


def test_registration_and_vector_entry_point():
    assert isinstance(gym.make("envs:chassis/MinimumTime-v0", prior_map="uniform").unwrapped, MinimumTimeEnv)
    vec = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", prior_map="uniform")
    assert isinstance(vec, MinimumTimeVectorEnv)
    obs, info = vec.reset(seed=0)
    assert obs.shape == (2, 4 + 3 * 2 + len(PREVIEW_DISTANCES))
    assert info["prior_map"].shape[0] == 2 and np.all(info["prior_mu_default"] == 0.5)
    for mode, kwargs in (("sync", {}), ("async", {"context": "spawn"})):  # spawn: fresh interpreters
        other = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode=mode, vector_kwargs=kwargs, prior_map="uniform")
        np.testing.assert_array_equal(other.reset(seed=0)[0], obs)
        other.close()


@pytest.mark.parametrize("scenario, t_switch, t_final", [("tab7", 1.349, 2.559), ("tab6", 1.882, 3.983)])
def test_oracle_reproduces_the_verified_times(scenario, t_switch, t_final):
    """docs/design.md#minimum-time: the optimal bang-bang on the true map, computed by the env (±0.5 %)."""
    env = MinimumTimeEnv(scenario=scenario, prior_map="true")
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(np.ones(2))
        done = terminated or truncated
    metrics = info["episode_metrics"]
    assert metrics["oracle_t_switch"] == pytest.approx(t_switch, rel=0.005)
    assert metrics["oracle_t_final"] == pytest.approx(t_final, rel=0.005)


def run_episode(env, action, seed=0):
    env.reset(seed=seed)
    total, steps = 0.0, 0
    while True:
        _, reward, terminated, truncated, info = env.step(action)
        total += reward
        steps += 1
        if terminated or truncated:
            return total, steps, terminated, truncated, info


def test_finish_line_time_is_interpolated_and_the_return_is_minus_time_and_penalty():
    env = MinimumTimeEnv(scenario="tab7", prior_map="true")
    total, steps, terminated, truncated, info = run_episode(env, np.ones(2))
    m = info["episode_metrics"]
    assert terminated and not truncated
    assert (steps - 1) * env.dt < m["t_final"] <= steps * env.dt
    assert m["v_final"] > 5.0 and m["success"] == 0.0  # full throttle arrives far too fast
    assert m["v_final_error"] == pytest.approx(abs(m["v_final"] - 3.0))
    assert np.isnan(m["t_switch"])  # it never braked
    assert m["limit_ratio"] == 0.0  # a missed terminal condition is not a maneuver
    assert total == pytest.approx(-m["t_final"] - m["v_final_error"], abs=1e-9)
    assert info["reward_terminal"] == pytest.approx(-m["v_final_error"])


def test_stopping_short_terminates_with_a_penalty():
    env = MinimumTimeEnv(scenario="tab7", prior_map="true")
    total, steps, terminated, truncated, info = run_episode(env, -np.ones(2))
    m = info["episode_metrics"]
    assert terminated and not truncated and np.isnan(m["t_final"]) and m["success"] == 0.0
    assert (
        m["distance_short"] == pytest.approx(12.0 - env.unwrapped.task.state.position[0]) and m["distance_short"] > 8.0
    )
    assert info["reward_terminal"] == pytest.approx(-3.0 - m["distance_short"])


def test_time_limit_truncates():
    env = MinimumTimeEnv(scenario="tab6", prior_map="true", time_limit_factor=1.0)
    _, steps, terminated, truncated, info = run_episode(env, np.zeros(2))  # coasting on drag
    assert truncated and not terminated
    assert steps * env.dt == pytest.approx(info["episode_metrics"]["oracle_t_final"] + 1.0, abs=env.dt)
    assert info["reward_terminal"] < -info["episode_metrics"]["distance_short"]


def test_preview_shows_the_prior_not_the_truth():
    uniform = MinimumTimeEnv(scenario="tab6", prior_map="uniform", prior_mu=0.5)
    true = MinimumTimeEnv(scenario="tab6", prior_map="true")
    obs_u, _ = uniform.reset(seed=0)
    obs_t, _ = true.reset(seed=0)
    preview = slice(4 + 3 * 2, None)
    np.testing.assert_allclose(obs_u[preview], 0.5)
    ahead = np.asarray(PREVIEW_DISTANCES)
    np.testing.assert_allclose(obs_t[preview], np.where((ahead >= 20) & (ahead < 25), 0.2, 0.5), rtol=1e-6)
    explicit = MinimumTimeEnv(scenario="tab6", prior_map=[(10.0, 14.0, 0.3)], prior_mu=0.6)
    obs_e, info = explicit.reset(seed=0)
    np.testing.assert_allclose(obs_e[preview], np.where((ahead >= 10) & (ahead < 14), 0.3, 0.6), rtol=1e-6)
    np.testing.assert_allclose(info["prior_map"][0], [10.0, 14.0, 0.3])


def test_the_observation_decodes_by_name_and_the_docstring_shows_its_layout():
    env = MinimumTimeEnv(scenario="tab6", prior_map="true")
    obs, _ = env.reset(seed=0)
    measured = env.observation_layout.decode(obs[None])
    assert measured["distance_to_go"][0] == pytest.approx(30.0)
    assert measured["target_speed"][0] == pytest.approx(3.0) and measured["speed"][0] == pytest.approx(3.0)
    np.testing.assert_allclose(measured["wheel_speed"][0], 3.0, rtol=1e-6)
    np.testing.assert_array_equal(measured["previous_action"][0], 0.0)
    assert measured["prior_mu_ahead"].shape == (1, len(PREVIEW_DISTANCES))
    assert OBSERVATION.table() in inspect.cleandoc(MinimumTimeEnv.__doc__)


@pytest.mark.parametrize("prior", ["uniform", [(8.0, 14.0, 0.15)]])
def test_the_braking_limit_feature_is_the_bang_bang_curve_of_the_prior_map(prior):
    """`prior_braking_limit` is V_lim(X) of the prior map, the curve the bang-bang baselines switch on, at the
    CG along the whole episode, whatever the true road (here with a patch the prior does not show); on a uniform
    prior it is the braking distance's speed."""
    env = MinimumTimeEnv(braking_limit_feature=True, prior_map=prior, prior_mu=0.5, patch_probability=1.0)
    assert env.observation_space.shape == (4 + 3 * 2 + len(PREVIEW_DISTANCES) + 1,)
    assert MinimumTimeEnv().observation_space.shape == (4 + 3 * 2 + len(PREVIEW_DISTANCES),)
    obs, info = env.reset(seed=4)
    x_final, v_final = info["x_final"], info["v_final_target"]
    prior_road = road_from_segments(info["prior_map"][None], np.array([info["prior_mu_default"]]), env.car.lambda_p0)
    points = env.unwrapped.task.oracle_points
    grid, curve = braking_limit_curve(
        prior_road, env.car, np.zeros(1), np.array([x_final]), np.array([v_final]), points
    )
    car = VehicleArrays.from_params(env.car)
    done, positions = False, []
    while not done:
        measured = env.observation_layout.decode(obs[None])
        position = x_final - measured["distance_to_go"][0]
        v_limit = measured["prior_braking_limit"][0]
        # float32 observations: 1e-6 relative in V_lim and in the distance to go (times a slope of ~2 /s)
        assert v_limit == pytest.approx(np.interp(position, grid[0], curve[0]), abs=2e-5)
        if prior == "uniform":  # full braking at μ = 0.5 with driving resistance: between μg and μg + F_DR(V_lim)/M
            squared = v_limit**2 - v_final**2
            most = 0.5 * GRAVITY + driving_resistance(np.array([v_limit]), car.drag)[0] / car.mass
            distance = max(x_final - position, 0.0)
            assert 2.0 * 0.5 * GRAVITY * distance * (1 - 1e-3) <= squared <= 2.0 * most * distance * (1 + 1e-3) + 1e-3
        positions.append(position)
        obs, _, terminated, truncated, _ = env.step(np.array([0.3, 0.3], dtype=np.float32))
        done = terminated or truncated
    assert positions[-1] > 0.9 * x_final  # the comparison covered the track


def test_estimated_prior_comes_from_the_estimation_run():
    env = MinimumTimeEnv(scenario="tab6")  # prior_map="estimated" is the default
    _, info = env.reset(seed=0)
    prior = info["prior_map"]
    centres = np.array([22.0, 10.0])
    from envs.core.roads.surfaces import map_mu_max

    mu = map_mu_max(prior[None], np.array([info["prior_mu_default"]]), centres[None, :])[0]
    np.testing.assert_allclose(mu, [0.2, 0.5], atol=0.05)
    assert prior.shape[0] > 5  # one segment per slip sweep


def test_reset_with_a_seed_fully_determines_the_episode():
    env = MinimumTimeEnv(prior_map="true", speed_noise_std=0.05)
    first = run_episode(env, np.array([0.8, 0.8]), seed=5)
    again = run_episode(env, np.array([0.8, 0.8]), seed=5)
    assert first[:4] == again[:4]
    np.testing.assert_equal(first[4]["episode_metrics"], again[4]["episode_metrics"])
    other = run_episode(env, np.array([0.8, 0.8]), seed=6)
    assert other[4]["episode_metrics"]["oracle_t_final"] != first[4]["episode_metrics"]["oracle_t_final"]


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"x_final_m": 3}, "unknown keyword"),
        ({"prior_map": "guess"}, "prior_map"),
        ({"prior_map": None}, "prior_map"),
        ({"friction_map": [(5.0, 2.0, 0.3)]}, "friction_map"),
        ({"friction_map": [(1.0, 2.0, -0.3)]}, "friction_map"),
        ({"x_final": (30.0, 10.0)}, "x_final"),
        ({"v_initial": float("nan")}, "v_initial"),
        ({"stop_speed": 2.0}, "stop_speed"),
        ({"simulation_frequency": 700}, "simulation_frequency"),
        ({"vehicle_params": {"mass": -1.0}}, "mass"),
        ({"scenario": "tab8"}, "scenario"),
    ],
)
def test_invalid_kwargs_raise_naming_the_key(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MinimumTimeEnv(**kwargs)


def test_nan_actions_raise_and_out_of_range_actions_are_clipped():
    env = MinimumTimeEnv(scenario="tab7", prior_map="true")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0.0]))
    other = MinimumTimeEnv(scenario="tab7", prior_map="true")
    other.reset(seed=0)
    np.testing.assert_array_equal(env.step(np.array([7.0, -9.0]))[0], other.step(np.array([1.0, -1.0]))[0])


@settings(max_examples=12, deadline=None)
@given(
    actions=st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=1, max_size=6),
    mass=st.sampled_from([300.0, 847.0, 3000.0]),
    mu=st.sampled_from([0.05, 0.3, 1.5]),
    lambda_p0=st.sampled_from([0.02, 0.16, 0.5]),
    vehicle=st.sampled_from(["fpev2_kanon", "e_runner"]),
)
def test_no_nan_for_bounded_action_sequences_at_parameter_edges(actions, mass, mu, lambda_p0, vehicle):
    env = MinimumTimeEnv(
        scenario="tab7",
        prior_map="true",
        mu_default=mu,
        lambda_p0=lambda_p0,
        vehicle=vehicle,
        vehicle_params={"mass": mass, "drag_a": 0.015 * mass * 9.81},
        x_final=3.0,
        v_initial=0.5,
        v_final=0.5,
    )
    size = env.action_space.shape[0]  # E-Runner: front-wheel drive, one action
    obs, _ = env.reset(seed=1)
    for k in range(600):
        obs, reward, terminated, truncated, info = env.step(np.array(actions[k % len(actions)])[:size])
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        assert np.all(np.isfinite(env.unwrapped.task.state.wheel_speed))
        if terminated or truncated:
            values = np.array(
                [
                    info["episode_metrics"][k]
                    for k in METRICS
                    if k not in ("t_final", "v_final", "v_final_error", "t_switch")
                ]
            )
            assert np.all(np.isfinite(values))
            obs, _ = env.reset()


def test_rgb_array_render():
    env = MinimumTimeEnv(scenario="tab6", prior_map="uniform", render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(200):
        env.step(np.ones(2))
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 10  # not a blank image
    assert MinimumTimeEnv(scenario="tab7", prior_map="true").render() is None


def test_reseeding_with_the_same_seed_replays_without_regenerating(monkeypatch):
    env = MinimumTimeEnv(x_final=(10.0, 20.0))
    first_obs, first_info = env.reset(seed=4)
    run_episode(env, np.ones(2), seed=4)
    calls = []
    task = env.unwrapped.task
    original = task.generate
    monkeypatch.setattr(task, "generate", lambda u: calls.append(len(u)) or original(u))
    obs, info = env.reset(seed=4)
    assert calls == []  # replayed from the pool history: no new estimation run
    np.testing.assert_array_equal(obs, first_obs)
    np.testing.assert_array_equal(info["prior_map"], first_info["prior_map"])
    env.reset(seed=5)
    assert calls == [16]  # a new seed generates a fresh pool


def test_pool_size_only_batches_work():
    """Generating 1 or 16 episodes ahead per row gives every row the same episode sequence."""
    sequences = []
    for pool_size in (1, 16):
        vec = MinimumTimeVectorEnv(num_envs=2, prior_map="true")
        vec.task.pool_size = pool_size
        vec.reset(seed=3)
        starts = []
        for _ in range(3):
            episode = vec.task.episode
            starts.append(np.stack([episode.x_final, episode.v_initial, episode.oracle_t_final]))
            vec.task.reset(np.arange(2))
        sequences.append(np.stack(starts))
    np.testing.assert_array_equal(sequences[0], sequences[1])
    assert MinimumTimeVectorEnv(num_envs=1024, prior_map="true").task.pool_size == 2


def test_an_estimator_map_can_be_given_as_an_explicit_prior():
    """prior_map accepts the estimator's own output: same preview as prior_map="estimated"."""
    estimated = MinimumTimeEnv(scenario="tab6")
    obs, info = estimated.reset(seed=0)
    rows = [tuple(row) for row in info["prior_map"] if row[0] < row[1]]
    explicit = MinimumTimeEnv(scenario="tab6", prior_map=rows, prior_mu=info["prior_mu_default"])
    obs_explicit, _ = explicit.reset(seed=0)
    np.testing.assert_array_equal(obs_explicit, obs)


def test_an_estimation_run_that_trusts_no_sweep_falls_back_on_the_uniform_prior():
    """Speed noise of 10 m/s keeps the measured speed below the estimator's 1 m/s floor in
    every sweep: the prior block was NaN; now it is the uniform prior_mu."""
    vec = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", speed_noise_std=10.0, prior_mu=0.4)
    obs, info = vec.reset(seed=0)
    assert np.all(np.isfinite(obs)) and vec.observation_space.contains(obs)
    assert np.all(info["prior_mu_default"] == 0.4)
    segments = info["prior_map"]
    used = segments[..., 1] > segments[..., 0]
    np.testing.assert_array_equal(segments[..., 2][used], 0.4)
