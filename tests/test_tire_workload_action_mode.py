"""TireWorkload-v0's action modes: `action_mode="torque"` (the default) is the wheel torque and steering rate,
unchanged; `"slip_target"` commands λ* = a₀·slip_target_max and α* = a₁·slip_angle_max, tracked by the env's inner
loops, the baselines' SRC and steering loop on the same measured signals: an agent commanding the λ-Method's pair is
the `lambda_method` baseline's episode. Baselines act on torques and refuse the slip mode; scoreboards run them on
torque-mode envs beside a slip-target agent."""

import gymnasium as gym
import numpy as np
import pytest
from env_checks import assert_vector_matches_singles, random_action_trace

import envs
from agents.evaluation import rollout
from agents.scoreboard import ControllerSpec, baseline_spec, run_scoreboard
from baselines import BASELINES, make_baseline
from baselines.tire_workload import LambdaMethod
from envs.tire_workload import TireWorkloadEnv

ENV_ID = "chassis/TireWorkload-v0"
SLIP = {"action_mode": "slip_target"}
NOISE = {"speed_noise_std": 0.05, "slip_angle_noise_std": 0.002}


def vector(n: int, **kwargs):
    return gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


class LambdaMethodTargets:
    """Commands the `lambda_method` baseline's (λ*, α*) as slip-target actions."""

    name, privileged = "lambda_method_targets", False

    def __init__(self, vec):
        self.baseline = make_baseline(ENV_ID, "lambda_method", vector(1, **_native(vec.unwrapped.config)))
        self.layout, task = vec.unwrapped.observation_layout, vec.unwrapped.task
        self.scales = (task.slip_target_max, task.rig.slip_angle_max)
        self.steered = task.steered

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        pass

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        slip, alpha = self.baseline.targets(self.layout.decode(obs), info)
        columns = [slip / self.scales[0]] + ([alpha / self.scales[1]] if self.steered else [])
        return np.stack(columns, axis=1)

    def episode_done(self, done: np.ndarray) -> None:
        pass


def _native(config: dict) -> dict:
    """The same env's keywords in the baselines' torque mode."""
    return {**config, "action_mode": "torque"}


def test_torque_mode_is_the_default_and_ignores_the_slip_keywords():
    kwargs = dict(duration=0.1, settle_time=0.02, **NOISE)
    default = random_action_trace(vector(2, **kwargs), 120, seed=3, amplitude=1.0)
    explicit = random_action_trace(vector(2, **kwargs, action_mode="torque", slip_target_max=0.2), 120, 3, 1.0)
    for a, b in zip(default, explicit):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("kwargs", [{}, NOISE, {"task": "slip_angle"}, {"scenario": "test", **NOISE}])
def test_commanding_the_lambda_methods_pair_is_the_lambda_method_baseline(kwargs):
    torque_env, slip_env = vector(4, **kwargs), vector(4, **kwargs, **SLIP)
    baseline = rollout(torque_env, make_baseline(ENV_ID, "lambda_method", torque_env), seed=11).metrics
    commanded = rollout(slip_env, LambdaMethodTargets(slip_env), seed=11).metrics
    for name, value in baseline.items():
        np.testing.assert_allclose(commanded[name], value, rtol=1e-9, atol=1e-12, err_msg=name)


@pytest.mark.parametrize("slip_target_max", [0.4, 0.2])
def test_the_loops_track_the_commanded_pair(slip_target_max):
    env = gym.make(ENV_ID, scenario="tab9", theta_deg=60.0, slip_target_max=slip_target_max, **SLIP)
    env.reset(seed=0)
    for _ in range(300):
        obs, *_ = env.step(np.array([0.5, 0.2]))
    measured = env.unwrapped.observation_layout.decode(obs[None])
    assert measured["slip"][0] == pytest.approx(0.5 * slip_target_max, abs=1e-4)
    assert measured["slip_angle"][0] == pytest.approx(0.2 * env.unwrapped.rig.slip_angle_max, abs=1e-4)
    np.testing.assert_allclose(measured["previous_action"][0], [0.5, 0.2], rtol=1e-7)  # the action, not the torque


def test_the_slip_loop_restarts_with_each_episode():
    """A second episode under the same seed and actions repeats the first: the loop's integral starts at 0."""
    env = TireWorkloadEnv(duration=0.05, settle_time=0.01, **SLIP)
    actions = np.random.default_rng(2).uniform(-1.0, 1.0, (25, 2))
    episodes = []
    for _ in range(2):
        trace = [env.reset(seed=5)[0]]
        trace += [env.step(action)[0] for action in actions]
        episodes.append(np.array(trace))
        assert np.any(env.unwrapped.task.episode.slip_integral != 0.0)
    np.testing.assert_array_equal(episodes[0], episodes[1])


@pytest.mark.parametrize("natural_frequency", [20.0, 100.0])
def test_the_inner_loop_runs_at_its_natural_frequency(natural_frequency):
    """The λ-Method's pair through a slip-target env at ω_n is the baseline built with that ω_n, and not the
    default one."""
    kwargs = dict(scenario="tab9", duration=0.3, settle_time=0.05)
    torque_env = vector(2, **kwargs)
    slip_env = vector(2, **kwargs, **SLIP, slip_control_natural_frequency=natural_frequency)
    commanded = rollout(slip_env, LambdaMethodTargets(slip_env), seed=3).metrics["directed_workload"]
    tuned = rollout(torque_env, LambdaMethod(torque_env, natural_frequency=natural_frequency), seed=3).metrics
    default = rollout(torque_env, LambdaMethod(torque_env), seed=3).metrics
    np.testing.assert_allclose(commanded, tuned["directed_workload"], rtol=1e-9)
    assert np.all(np.abs(commanded - default["directed_workload"]) > 1e-6)


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"policy_frequency": 50}, "policy_frequency=50 is invalid with action_mode='slip_target': .* 75 Hz"),
        ({"slip_control_natural_frequency": 20.0, "policy_frequency": 25}, "the steering loop's 30"),
        ({"speed": 60.0, "slip_target_max": 0.5}, r"slip_target_max=0.5 is invalid with speed=\(60.0, 60.0\)"),
    ],
)
def test_slip_target_settings_the_loops_cannot_hold_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make(ENV_ID, **SLIP, **kwargs)
    gym.make(ENV_ID, **kwargs)  # torque mode has no inner loops


@pytest.mark.parametrize(
    "kwargs",
    [
        {"policy_frequency": 75, "simulation_frequency": 750},  # ω_n·dt = 0.8, the limit
        {"slip_control_natural_frequency": 20.0, "policy_frequency": 25, "task": "slip_angle"},  # no steering loop
        {"slip_control_natural_frequency": 24.0, "policy_frequency": 30, "simulation_frequency": 300},  # both limits
        {"speed": 60.0, "slip_target_max": 0.4},  # a wheel-speed target of 100 m/s, the bound
    ],
)
def test_slip_target_settings_at_the_limits_are_accepted(kwargs):
    gym.make(ENV_ID, **SLIP, **kwargs).reset(seed=0)


@pytest.mark.parametrize(
    "key,value",
    [
        ("action_mode", "slip"),
        ("action_mode", None),
        ("slip_target_max", 0.0),
        ("slip_target_max", 0.95),
        ("slip_control_natural_frequency", 0.5),
        ("slip_control_natural_frequency", float("nan")),
    ],
)
def test_invalid_action_keywords_are_refused_naming_them(key, value):
    with pytest.raises(ValueError, match=key):
        gym.make(ENV_ID, **{key: value})


def test_the_action_keywords_are_carried_from_training_to_scoring():
    keys = envs.observation_keywords(ENV_ID)
    assert {"action_mode", "slip_target_max", "slip_control_natural_frequency", "force_feature"} <= set(keys)
    trained = envs.observation_overrides(ENV_ID, {**SLIP, "slip_target_max": 0.3})
    assert (trained["action_mode"], trained["slip_target_max"]) == ("slip_target", 0.3)
    scoring = envs.observation_overrides(ENV_ID, {"scenario": "test"})
    assert (scoring["action_mode"], scoring["slip_target_max"]) == ("torque", 0.4)


def test_every_baseline_refuses_a_slip_target_env():
    vec = vector(1, **SLIP)
    for name in BASELINES[ENV_ID]:
        with pytest.raises(ValueError, match=f"baseline '{name}' acts on the wheel torque and steering rate: "):
            make_baseline(ENV_ID, name, vec)


def test_a_scoreboard_runs_baselines_in_torque_mode_beside_a_slip_target_agent():
    agent = ControllerSpec("agent", LambdaMethodTargets)
    board = run_scoreboard(ENV_ID, [baseline_spec(ENV_ID, "lambda_method"), agent], 3, 1000, SLIP, record=False)
    baseline, commanded = board.scores
    assert baseline.env_overrides == {"action_mode": "torque"} and commanded.env_overrides == {}
    plain = run_scoreboard(ENV_ID, [baseline_spec(ENV_ID, "lambda_method")], 3, 1000, {}, record=False)
    for name, value in plain.scores[0].result.metrics.items():
        np.testing.assert_array_equal(baseline.result.metrics[name], value)
        np.testing.assert_allclose(commanded.result.metrics[name], value, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("task", ["direction", "slip_angle"])
def test_the_vector_env_and_the_single_env_agree_in_slip_target_mode(task):
    kwargs = dict(duration=0.1, settle_time=0.02, task=task, **NOISE, **SLIP)
    vec = vector(3, **kwargs)
    singles = [TireWorkloadEnv(**kwargs) for _ in range(3)]
    shape = vec.action_space.shape
    ends = assert_vector_matches_singles(vec, singles, 11, lambda rng: rng.uniform(-1.0, 1.0, shape), 120)
    assert ends >= 3  # every row went through an autoreset
