"""chassis/StickSlip-v0: API contracts, references, metrics, vectorisation, validation."""

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from envs.stick_slip import METRICS, StickSlipEnv, StickSlipVectorEnv
from envs.task import LogScale

ENV_ID = "chassis/StickSlip-v0"


def test_registration_spaces_and_render():
    assert isinstance(gym.make("envs:chassis/StickSlip-v0").unwrapped, StickSlipEnv)
    vec = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    assert isinstance(vec, StickSlipVectorEnv)
    assert vec.single_action_space.shape == (1,) and vec.single_observation_space.shape == (7,)
    env = gym.make(ENV_ID, render_mode="rgb_array", scenario="step")
    env.reset(seed=0)
    for _ in range(30):
        env.step([0.01])
    frame = env.render()
    assert frame.ndim == 3 and frame.std() > 10


def test_log_scaling_round_trips_and_resolves_micrometres():
    x = np.array([-1.0, -1e-3, -1e-6, 0.0, 3e-7, 1e-6, 2e-5, 0.5])
    scale = LogScale(1e-6, 6.0)
    np.testing.assert_allclose(scale.decode(scale.encode(x)), x, rtol=1e-9, atol=1e-18)
    assert scale.encode(np.array([1e-6]))[0] == pytest.approx(np.log10(2) / 6)
    assert scale.encode(np.array([1.0]))[0] == pytest.approx(1.0, abs=1e-6)


def test_no_control_leaves_the_mass_at_rest_and_the_metrics_measure_the_reference():
    env = StickSlipEnv(scenario="step", moves=2)
    env.reset(seed=3)
    task = env.unwrapped.task
    lengths = task.moves[0, :2, 2].copy()
    total = 0.0
    while True:
        _, reward, terminated, truncated, info = env.step(np.zeros(1))
        total += reward
        if terminated or truncated:
            break
    m = info["episode_metrics"]
    assert set(m) == set(METRICS)
    assert abs(task.state.position[0]) < 1e-12  # no force, no motion
    assert m["dwell_1_error_um"] == pytest.approx(abs(lengths[0]) * 1e6, rel=1e-6)
    assert m["dwell_2_error_um"] == pytest.approx(abs(lengths.sum()) * 1e6, rel=1e-6)
    assert np.isnan(m["dwell_3_error_um"]) and m["final_dwell_error_um"] == m["dwell_2_error_um"]
    assert m["control_effort"] == 0.0
    assert task.steps[0] * env.unwrapped.dt == pytest.approx(
        task.moves[0, 2, 0], abs=1e-3
    )  # the next slot starts after the last dwell
    assert info["reward_error"] == pytest.approx(-np.log10(1 + abs(lengths.sum()) / 1e-6) / 6, rel=1e-6)


def test_force_moves_the_mass_and_effort_is_penalised():
    env = StickSlipEnv(scenario="step", effort_weight=0.01)
    env.reset(seed=0)
    for _ in range(20):
        _, _, _, _, info = env.step(np.array([0.1]))  # 10 N ≫ F_s
    assert env.unwrapped.task.state.velocity[0] > 0.05
    assert info["reward_effort"] == pytest.approx(-0.01 * 0.1**2)


def full_force_episode(env) -> tuple[list[float], list[dict], bool]:
    """Full force until the episode ends: the true errors [m], the infos, and whether it terminated."""
    env.reset(seed=0)
    errors, infos = [], []
    while True:
        _, _, terminated, truncated, info = env.step(np.ones(1))
        errors.append(env.unwrapped.task.trace_signals()["error_um"][0] * 1e-6)
        infos.append(info)
        if terminated or truncated:
            return errors, infos, terminated


def test_without_a_runaway_bound_a_runaway_mass_runs_to_the_end():
    errors, infos, terminated = full_force_episode(StickSlipEnv(moves=1, move_duration=0.5, dwell_time=0.5))
    assert not terminated and len(errors) == 1000 and abs(errors[-1]) > 1.0
    assert infos[-1]["episode_metrics"]["runaway"] == 0.0
    assert all(info["reward_runaway"] == 0.0 for info in infos)


def test_a_runaway_ends_the_episode_and_is_charged_every_step_it_cuts_off():
    env = StickSlipEnv(moves=1, move_duration=0.5, dwell_time=0.5, runaway_error=0.01)
    errors, infos, terminated = full_force_episode(env)
    assert terminated and abs(errors[-1]) > 0.01 and max(abs(e) for e in errors[:-1]) <= 0.01
    worst_inside = np.log10(1 + 0.01 / 1e-6) / 6 + 1e-3  # the error at the bound and full effort
    assert infos[-1]["reward_runaway"] == pytest.approx(-worst_inside * (1000 - len(errors)), rel=1e-12)
    assert all(info["reward_runaway"] == 0.0 for info in infos[:-1])
    metrics = infos[-1]["episode_metrics"]
    assert metrics["runaway"] == 1.0
    # It ran away before its only dwell: the dwell carries the error it ended with, not a perfect 0.
    ended_with = abs(errors[-1]) * 1e6
    assert metrics["dwell_error_um"] == metrics["dwell_1_error_um"] == pytest.approx(ended_with, rel=1e-9)
    assert metrics["dwell_error_um"] > 0.01 * 1e6


def test_a_vector_env_restarts_a_runaway_row_and_counts_it_once():
    vec = StickSlipVectorEnv(2, moves=1, move_duration=0.5, dwell_time=0.5, runaway_error=0.01)
    vec.reset(seed=0)
    for _ in range(40):
        _, _, terminated, _, info = vec.step(np.array([[1.0], [0.0]]))
        if terminated.any():
            break
    assert terminated.tolist() == [True, False]
    assert info["final_info"]["episode_metrics"]["runaway"][0] == 1.0
    assert vec.unwrapped.task.episode.runaway.tolist() == [0.0, 0.0]  # the new episode starts afresh


def test_invalid_input_is_rejected_with_a_clear_message():
    for kwargs, words in (
        ({"friction_model": "dahl"}, "friction_model"),
        ({"reference": "sine"}, "reference"),
        ({"static": 0.5}, "static"),
        ({"moves": 0}, "moves"),
        ({"simulation_frequency": 1500}, "simulation_frequency"),
        ({"stiffness": 1.0}, "unknown"),
    ):
        with pytest.raises(ValueError, match=words):
            StickSlipEnv(**kwargs)
    env = StickSlipEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.inf]))


@settings(max_examples=12, deadline=None)
@given(model=st.sampled_from(["lugre", "karnopp"]), edge=st.sampled_from([0, 1]), seed=st.integers(0, 2**31))
def test_no_nan_at_the_parameter_edges(model, edge, seed):
    ranges = {"mass": (0.01, 100.0), "sigma0": (1e3, 1e8), "sigma1": (0.0, 1e5), "sigma2": (0.0, 100.0)}
    ranges["stribeck_velocity"] = (1e-5, 0.1)
    kwargs = {key: value[edge] for key, value in ranges.items()}
    # A stick band Karnopp's explicit update can resolve for the lightest mass at 10 kHz.
    kwargs.update(coulomb=1.0, static=(1.5, 100.0)[edge], stick_velocity=0.005)
    env = StickSlipEnv(scenario="step", friction_model=model, **kwargs)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(300):
        obs, reward, _, _, _ = env.step(rng.choice([-1.0, 1.0], 1) * rng.uniform(0, 1))
        state = env.unwrapped.task.state
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        assert np.isfinite(state.position[0]) and np.isfinite(state.velocity[0]) and np.isfinite(state.bristle[0])


def explicit_paper_run(control_dt: float = 1e-3, dt: float = 1e-6) -> float:
    """RMS tracking error [µm] of the PID on eq. 36, the LuGre plant integrated by explicit
    Euler at 1 µs (pure Python floats), errors sampled at the control instants like the env."""
    from envs.core.control.friction_compensation import PIDLaw
    from envs.core.plants.positioning import paper_moves, reference

    law, moves = PIDLaw(), paper_moves()[None]
    law.reset(1)
    s0, s1, s2, fc, fs, vs = 1e5, np.sqrt(1e5), 0.4, 1.0, 1.5, 0.001
    x = v = z = 0.0
    steps, substeps, square_sum = int(round(16.0 / control_dt)), int(round(control_dt / dt)), 0.0
    for i in range(steps):
        x_ref, v_ref, a_ref, _ = reference(moves, np.array([i * control_dt]))
        u = float(law.control(x_ref - x, v_ref - v, a_ref, np.array([v]), control_dt)[0])
        for _ in range(substeps):
            g = fc + (fs - fc) * np.exp(-((v / vs) ** 2))
            z_rate = v - s0 * abs(v) * z / g
            friction = s0 * z + s1 * z_rate + s2 * v
            x, v, z = x + dt * v, v + dt * (u - friction), z + dt * z_rate
        x_next = reference(moves, np.array([(i + 1) * control_dt]))[0][0]
        square_sum += (x_next - x) ** 2
    return float(np.sqrt(square_sum / steps)) * 1e6


def test_integration_at_the_default_substep_matches_a_fine_explicit_reference():
    """The paper reference under the PID at the default 1 kHz control: the exact-bristle
    scheme at 0.1 ms against explicit Euler at 1 µs, RMS tracking error within 1 %."""
    from agents.evaluation import rollout
    from baselines import make_baseline

    vec = gym.make_vec(ENV_ID, num_envs=1, vectorization_mode="vector_entry_point", reference="paper")
    rms = rollout(vec, make_baseline(ENV_ID, "pid", vec), seed=0).metrics["rms_error_um"][0]
    assert rms == pytest.approx(explicit_paper_run(), rel=0.01)


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"simulation_frequency": 1000000, "policy_frequency": 1000}, "simulation_frequency"),
        ({"policy_frequency": 1, "simulation_frequency": 1000}, "policy_frequency"),
        ({"stick_velocity": 0.05}, "stick_velocity"),
        ({"sigma0": 500.0}, "sigma0"),
        ({"stribeck_velocity": 1.0}, "stribeck_velocity"),
        ({"force_limit": 1e5}, "force_limit"),
        ({"disturbance_frequency": 1000.0}, "disturbance_frequency"),
        ({"position_noise_std": 0.01}, "position_noise_std"),
        ({"runaway_error": 0.0}, "runaway_error"),
        ({"force_rate_max": 1e8}, "force_rate_max"),
    ],
)
def test_parameters_out_of_their_physical_range_are_refused(kwargs, key):
    with pytest.raises(ValueError, match=rf"{key}=.* is invalid: expected .*in \["):
        StickSlipEnv(**kwargs)


@pytest.mark.parametrize(
    "kwargs, words",
    [
        # Explicit viscous friction: F_v·dt/m = 100·1e-3/0.01 = 10 diverged to inf.
        ({"friction_model": "karnopp", "sigma2": 100.0, "mass": 0.01, "simulation_frequency": 1000}, "sigma2·dt/mass"),
        # Coulomb friction jumps the velocity 0.1 m/s per step: the 0.86 mm/s stick band never catches it.
        (
            {"friction_model": "karnopp", "coulomb": 10.0, "static": 10.0, "mass": 0.1, "simulation_frequency": 1e3},
            "stick_velocity",
        ),
        # A 10 ms dwell between 10 Hz control instants is never measured: a blank dwell metric.
        ({"dwell_time": 0.01, "policy_frequency": 10}, "dwell_time"),
    ],
)
def test_combinations_the_plant_cannot_run_are_refused(kwargs, words):
    with pytest.raises(ValueError, match=words):
        StickSlipEnv(**kwargs)


def test_explicit_karnopp_at_the_edge_of_the_viscous_bound_stays_finite():
    rates = {"simulation_frequency": 1000, "policy_frequency": 1000}
    env = StickSlipEnv(friction_model="karnopp", sigma2=100.0, mass=0.1, stick_velocity=0.01, **rates)
    env.reset(seed=0)
    for k in range(500):
        obs, reward, *_ = env.step(np.array([(-1.0) ** (k // 50)]))
    assert np.all(np.isfinite(obs)) and np.isfinite(reward) and np.isfinite(env.unwrapped.task.state.velocity).all()


def test_a_friction_free_lugre_plant_runs_finite():
    """coulomb = static = 0 is inside the ranges: g(v) = 0 once divided the bristle rate by
    zero (NaN rewards); the bristles now relax at once and only viscous friction is left."""
    env = StickSlipEnv(coulomb=0.0, static=0.0, scenario="step")
    env.reset(seed=0)
    for k in range(300):
        obs, reward, *_ = env.step(np.array([0.2 * (-1.0) ** (k // 30)]))
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    assert np.isfinite(env.unwrapped.task.state.bristle).all()


def documented_nan(config: dict):
    """The metrics StickSlip-v0 documents as NaN: dwells the reference does not have."""
    used = 4 if config["reference"] == "paper" else config["moves"]
    return lambda name: name in {f"dwell_{k + 1}_error_um" for k in range(used, 4)}


SHORT_MOVES = {
    "move_duration": st.sampled_from([0.005, 0.02, (0.005, 0.05)]),
    "dwell_time": st.sampled_from([0.01, 0.03, (0.01, 0.1), 0.1]),
}


@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_any_accepted_keywords_run_to_finite_results(data):
    """Keyword sets drawn from the validators' domains (edges and inside; short moves and
    dwells so episodes end): construction refuses them naming a key, or random, bang-bang
    and far-outside actions run through an autoreset (when the episode fits the step
    budget) with finite observations inside the space, finite rewards, and finite metrics
    except the documented NaN of dwells the reference does not have."""
    from domain_draws import construct, keyword_sets, run_finite

    from envs.stick_slip import VALIDATORS

    kwargs = data.draw(keyword_sets(VALIDATORS, SHORT_MOVES))
    vec = construct(ENV_ID, kwargs, VALIDATORS)
    if vec is None:
        return
    task = vec.unwrapped.task
    steps = max(2, 5000 // task.n_substeps)
    kind = data.draw(st.sampled_from(["uniform", "bang_bang", "outside"]))
    state = lambda: (task.state.position, task.state.velocity, task.state.bristle)  # noqa: E731
    run_finite(vec, steps, data.draw(st.integers(0, 2**32)), kind, documented_nan(vec.unwrapped.config), state)
