"""chassis/TireWorkload-v0: API contracts, physics, metrics, vectorisation, validation."""

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agents.evaluation import rollout
from baselines import make_baseline
from envs.core.tires.combined_slip import TIRE_MODELS, best_slip_for_angle
from envs.tire_workload import METRICS, TireWorkloadEnv, TireWorkloadVectorEnv

ENV_ID = "chassis/TireWorkload-v0"


def test_registration_spaces_and_render():
    assert isinstance(gym.make("envs:chassis/TireWorkload-v0").unwrapped, TireWorkloadEnv)
    vec = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    assert isinstance(vec, TireWorkloadVectorEnv)
    assert vec.single_action_space.shape == (2,) and vec.single_observation_space.shape == (10,)
    assert gym.make(ENV_ID, task="slip_angle").action_space.shape == (1,)
    for mode in ("sync", "async"):
        other = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode=mode)
        np.testing.assert_array_equal(other.reset(seed=3)[0], vec.reset(seed=3)[0])
        other.close()
    env = gym.make(ENV_ID, render_mode="rgb_array", task="slip_angle")
    env.reset(seed=0)
    for _ in range(50):
        env.step([0.4])
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.std() > 10


def episode(env, action, seed=0):
    env.reset(seed=seed)
    total = 0.0
    while True:
        _, reward, terminated, truncated, info = env.step(action)
        total += reward
        if terminated or truncated:
            return total, info


def test_free_rolling_wheel_has_no_force_and_a_locked_wheel_slides():
    env = TireWorkloadEnv(scenario="tab9", tire_model="lambda_method", theta_deg=0.0)
    total, info = episode(env, np.zeros(2))
    m = info["episode_metrics"]
    assert abs(total) < 1e-6 and m["workload"] < 1e-6 and m["peak_abs_slip"] < 1e-6
    # Full braking torque locks the wheel: λ → −1, pure braking force μ(1)N < μmax N.
    env = TireWorkloadEnv(scenario="tab9", tire_model="lambda_method", theta_deg=180.0)
    _, info = episode(env, np.array([-1.0, 0.0]))
    m = info["episode_metrics"]
    assert m["peak_abs_slip"] == pytest.approx(1.0) and m["mean_fx"] < -0.5
    assert 0.5 < m["directed_workload"] < 0.9 and m["direction_error_deg"] == pytest.approx(0.0, abs=1e-6)


def test_wheel_spin_up_follows_the_rotational_dynamics():
    """Before the tire bites, J dω/dt = T − r F_x with the lagged torque."""
    env = TireWorkloadEnv(
        scenario="tab9", tire_model="brush", theta_deg=0.0, policy_frequency=1000, simulation_frequency=1000
    )
    env.reset(seed=0)
    task = env.unwrapped.task
    rig = task.rig
    for _ in range(20):
        wheel_before = task.state.wheel_speed[0]
        torque_before = task.state.motor_torque[0]
        env.step(np.array([1.0, 0.0]))
        lag, mean = (
            np.exp(-1e-3 / rig.time_constant),
            rig.time_constant / 1e-3 * (1 - np.exp(-1e-3 / rig.time_constant)),
        )
        torque_mean = rig.torque_max + (torque_before - rig.torque_max) * mean
        force = task.episode.fx[0] * task.conditions.normal_load[0]  # the end force of the step
        expected = (torque_mean / rig.radius - force) * 1e-3 / rig.wheel_mass
        assert task.state.wheel_speed[0] - wheel_before == pytest.approx(expected, rel=0.05)
        assert task.state.motor_torque[0] == pytest.approx(rig.torque_max + (torque_before - rig.torque_max) * lag)


def test_steering_is_rate_and_range_limited():
    env = TireWorkloadEnv(scenario="tab9", theta_deg=90.0)
    env.reset(seed=0)
    task = env.unwrapped.task
    env.step(np.array([0.0, 1.0]))
    assert task.state.slip_angle[0] == pytest.approx(task.rig.steer_rate_max * env.unwrapped.dt)
    for _ in range(400):
        obs, *_ = env.step(np.array([0.0, 5.0]))  # clipped to +1
    assert task.state.slip_angle[0] == pytest.approx(task.rig.slip_angle_max)
    assert obs[3] == pytest.approx(1.0) and obs[4] == pytest.approx(0.0)


def test_reward_is_the_directed_force_and_metrics_cover_the_steady_part():
    env = TireWorkloadEnv(scenario="tab9", tire_model="magic_formula", theta_deg=60.0, duration=0.5, settle_time=0.2)
    env.reset(seed=0)
    task = env.unwrapped.task
    directed = []
    for k in range(250):
        _, reward, _, truncated, info = env.step(np.array([0.3, 0.5 if k < 60 else 0.0]))
        fx, fy = task.episode.fx[0], task.episode.fy[0]
        projection = (fx * np.cos(np.pi / 3) + fy * np.sin(np.pi / 3)) / task.tire.mu_max[0]
        assert reward == pytest.approx(projection) and info["reward_force"] == pytest.approx(projection)
        directed.append(projection)
    assert truncated
    m = info["episode_metrics"]
    assert set(m) == set(METRICS)
    assert m["directed_workload"] == pytest.approx(np.mean(directed[100:]))
    assert m["limit_ratio"] == pytest.approx(m["directed_workload"] / m["oracle_directed_workload"])
    assert m["oracle_directed_workload"] == pytest.approx(1.0, abs=1e-6)


def test_slip_angle_task_follows_the_corner_and_penalises_the_wrong_direction():
    env = TireWorkloadEnv(scenario="cornering", tire_model="lambda_method", direction="traction", slip_angle_peak=0.2)
    obs, _ = env.reset(seed=1)
    task = env.unwrapped.task
    assert obs[6] == 1.0 and obs[7] == 0.0
    peak = task.conditions.alpha_peak[0]
    assert abs(peak) == pytest.approx(0.2)
    for k in range(250):
        obs, reward, _, _, info = env.step(np.array([-0.3]))  # braking in a traction corner
    t = 250 * env.unwrapped.dt
    assert task.state.slip_angle[0] == pytest.approx(peak * np.sin(np.pi * t / 1.0) ** 2)
    assert obs[3] == pytest.approx(task.state.slip_angle[0] / task.rig.slip_angle_max, rel=1e-6)
    assert info["reward_wrong_direction"] < 0 and reward < info["reward_force"]
    _, info = episode(env, np.array([-0.3]), seed=1)
    m = info["episode_metrics"]
    assert m["directed_workload"] == 0.0 and np.isnan(m["direction_error_deg"]) and m["mean_fx"] < 0


@pytest.mark.parametrize("model", TIRE_MODELS)
def test_slip_angle_oracle_equals_a_solve_at_every_steady_step(model):
    env = TireWorkloadEnv(scenario="cornering", tire_model=model, slip_angle_peak=(0.05, 0.15), lambda_p0=(0.08, 0.2))
    _, info = episode(env, np.array([0.0]), seed=4)
    task = env.unwrapped.task
    ends = (np.arange(task.settle_steps, task.max_steps) + 1) * task.dt
    alpha = task.conditions.alpha_peak[0] * np.sin(np.pi * ends / (task.max_steps * task.dt)) ** 2
    _, eta = best_slip_for_angle(model, alpha[None, :], task.tire, task.conditions.forward)
    assert info["episode_metrics"]["oracle_directed_workload"] == pytest.approx(eta.mean(), abs=1e-4)


def test_the_drive_must_reach_the_tires_limit():
    with pytest.raises(ValueError, match="torque_max"):
        TireWorkloadEnv(normal_load=(1000.0, 8000.0))
    TireWorkloadEnv(normal_load=(1000.0, 8000.0), torque_max=2500.0)  # μmax 1 · 8 kN · 0.302 m


def test_rig_integration_at_the_default_step_matches_a_fine_reference():
    """The semi-implicit wheel at 2 ms against 0.05 ms substeps, on every tire model and task."""
    for model in TIRE_MODELS:
        for kwargs in ({"scenario": "default"}, {"scenario": "cornering", "direction": "braking"}):
            results = []
            for sim in (500, 20000):
                vec = gym.make_vec(
                    ENV_ID,
                    num_envs=6,
                    vectorization_mode="vector_entry_point",
                    tire_model=model,
                    simulation_frequency=sim,
                    **kwargs,
                )
                controller = make_baseline(ENV_ID, "lambda_method", vec)
                results.append(rollout(vec, controller, seed=5).metrics)
            coarse, fine = results
            np.testing.assert_allclose(coarse["directed_workload"], fine["directed_workload"], rtol=0.005)
            np.testing.assert_allclose(coarse["peak_abs_slip"], fine["peak_abs_slip"], rtol=0.02)


def test_invalid_input_is_rejected_with_a_clear_message():
    for kwargs, words in (
        ({"tire_model": "pacejka"}, "tire_model"),
        ({"task": "drift"}, "task"),
        ({"theta_deg": 200}, "theta_deg"),
        ({"mu_max": (0.8, 0.2)}, "mu_max"),
        ({"settle_time": 2.0}, "settle_time"),
        ({"task": "slip_angle", "slip_angle_peak": 0.5}, "slip_angle_peak"),
        ({"simulation_frequency": 750}, "simulation_frequency"),
        ({"wheel_speed": 3}, "unknown"),
    ):
        with pytest.raises(ValueError, match=words):
            TireWorkloadEnv(**kwargs)
    env = TireWorkloadEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0.0]))


@settings(max_examples=15, deadline=None)
@given(
    model=st.sampled_from(TIRE_MODELS),
    task=st.sampled_from(["direction", "slip_angle"]),
    edge=st.sampled_from(["low", "high"]),
    seed=st.integers(0, 2**31),
)
def test_no_nan_at_the_parameter_edges(model, task, edge, seed):
    pick = 0 if edge == "low" else 1
    ranges = {
        "speed": (0.5, 60.0),
        "normal_load": (100.0, 20000.0),
        "mu_max": (0.05, 2.0),
        "lambda_p0": (0.02, 0.5),
        "phi": (0.2, 2.0),
    }
    kwargs = {key: value[pick] for key, value in ranges.items()}
    env = TireWorkloadEnv(tire_model=model, task=task, duration=0.2, settle_time=0.05, torque_max=3e4, **kwargs)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(100):
        obs, reward, _, truncated, info = env.step(rng.choice([-1.0, 1.0], env.action_space.shape) * rng.uniform(0, 1))
        task_state = env.unwrapped.task.state
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        assert np.all(np.isfinite([task_state.wheel_speed[0], task_state.motor_torque[0], task_state.slip_angle[0]]))
    assert truncated
    assert all(np.isfinite(v) or key == "direction_error_deg" for key, v in info["episode_metrics"].items())


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"wheel_radius": 2.0}, "wheel_radius"),
        ({"wheel_inertia": 0.01}, "wheel_inertia"),
        ({"torque_max": 1e5}, "torque_max"),
        ({"slip_angle_max": 1.0}, "slip_angle_max"),
        ({"steer_rate_max": 100.0}, "steer_rate_max"),
        ({"policy_frequency": 1, "simulation_frequency": 100}, "policy_frequency"),
        ({"simulation_frequency": 10}, "simulation_frequency"),
        ({"slip_angle_noise_std": 1.0}, "slip_angle_noise_std"),
    ],
)
def test_parameters_out_of_their_physical_range_are_refused(kwargs, key):
    with pytest.raises(ValueError, match=rf"{key}=.* is invalid: expected .*in \["):
        TireWorkloadEnv(**kwargs)


def test_the_memory_guard_names_the_rate_keywords():
    """A batch whose substep buffers would not fit in memory is refused before allocating them."""
    with pytest.raises(ValueError, match="simulation_frequency, policy_frequency"):
        TireWorkloadVectorEnv(num_envs=10**6, policy_frequency=10, simulation_frequency=100000)


def test_a_long_slip_angle_episode_solves_its_oracle_in_fixed_memory():
    """60 s at 10 kHz control: the corner oracle's mean over 6e5 steady steps is taken in
    chunks (it once held them all), and equals the short-chunk reference."""
    import envs.tire_workload as module

    kwargs = dict(task="slip_angle", duration=60.0, policy_frequency=10000, simulation_frequency=10000, speed=10.0)
    env = TireWorkloadEnv(**kwargs)
    env.reset(seed=0)
    value = env.unwrapped.task.oracle.directed_workload[0]
    chunk, module.ORACLE_CHUNK = module.ORACLE_CHUNK, 10**7
    try:
        reference = TireWorkloadEnv(**kwargs)
        reference.reset(seed=0)
    finally:
        module.ORACLE_CHUNK = chunk
    assert value == pytest.approx(reference.unwrapped.task.oracle.directed_workload[0], rel=1e-12)


SHORT = {"duration": st.sampled_from([0.01, 0.05, 0.2]), "settle_time": st.sampled_from([0.0, 0.005, 0.02])}


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_any_accepted_keywords_run_to_finite_results(data):
    """Keyword sets drawn from the validators' domains (edges and inside; short episodes):
    construction refuses them naming a key, or random, bang-bang and far-outside actions run
    through an autoreset with finite observations inside the space, finite rewards and
    finite metrics except the documented NaN direction error of the slip_angle task."""
    from domain_draws import construct, keyword_sets, run_finite

    from envs.tire_workload import VALIDATORS

    kwargs = data.draw(keyword_sets(VALIDATORS, SHORT))
    vec = construct(ENV_ID, kwargs, VALIDATORS)
    if vec is None:
        return
    task = vec.unwrapped.task
    steps = min(task.max_steps + 1, max(2, 5000 // task.n_substeps))
    kind = data.draw(st.sampled_from(["uniform", "bang_bang", "outside"]))
    state = lambda: (task.state.wheel_speed, task.state.motor_torque, task.state.slip_angle)  # noqa: E731
    steered = vec.unwrapped.config["task"] == "direction"
    may_be_nan = lambda name: name == "direction_error_deg" and not steered  # noqa: E731
    ends = run_finite(vec, steps, data.draw(st.integers(0, 2**32)), kind, may_be_nan, state)
    assert ends == vec.num_envs or steps <= task.max_steps


@pytest.mark.parametrize("task", ["direction", "slip_angle"])
def test_force_feature_observes_the_force_the_reward_and_extremum_seeking_read(task):
    """`tire_force` is F/N of the last step: its component along θ over μmax is `reward_force`; the
    other ten entries are the plain env's, and the baselines score the same with it."""
    kwargs = dict(scenario="tab9", tire_model="magic_formula", theta_deg=60.0, task=task)
    plain, with_force = TireWorkloadEnv(**kwargs), TireWorkloadEnv(force_feature=True, **kwargs)
    assert with_force.observation_space.shape == (12,) and plain.observation_space.shape == (10,)
    obs, _ = with_force.reset(seed=4)
    np.testing.assert_array_equal(obs[:10], plain.reset(seed=4)[0])
    assert np.all(obs[10:] == 0.0)  # rolling freely at α = 0: no force
    mu = with_force.unwrapped.task.tire.mu_max[0]
    action = np.array([0.3, 0.5]) if task == "direction" else np.array([0.3])
    for _ in range(40):
        obs, reward, _, _, info = with_force.step(action)
        np.testing.assert_array_equal(obs[:10], plain.step(action)[0])
        force = with_force.unwrapped.observation_layout.decode(obs[None])["tire_force"][0]
        if task == "direction":
            assert (force[0] * np.cos(np.pi / 3) + force[1] * np.sin(np.pi / 3)) / mu == pytest.approx(reward, rel=1e-6)
        else:
            assert np.hypot(*force) / mu == pytest.approx(info["reward_force"], rel=1e-6)
    assert np.hypot(*force) > 0.1
    assert np.all(with_force.reset(seed=5)[0][10:] == 0.0)  # the last episode's force is gone
    vec = TireWorkloadVectorEnv(num_envs=2, force_feature=True, duration=0.02, settle_time=0.01, **kwargs)
    vec.reset(seed=1)
    for _ in range(10):
        obs, _, _, truncated, _ = vec.step(np.full((2, with_force.action_space.shape[0]), 0.3))
    assert truncated.all() and np.all(obs[:, 10:] == 0.0)  # same-step autoreset: the new episode's first obs
    for name in ("extremum_seeking", "lambda_method"):
        metrics = []
        for extra in ({}, {"force_feature": True}):
            vec = TireWorkloadVectorEnv(num_envs=2, **kwargs, **extra)
            metrics.append(rollout(vec, make_baseline(ENV_ID, name, vec), seed=7).metrics["directed_workload"])
        np.testing.assert_array_equal(metrics[0], metrics[1])
