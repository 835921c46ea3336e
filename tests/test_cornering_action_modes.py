"""Cornering-v0's action modes: `"torque"` (the default, unchanged), `"slip_target"` (four slip commands tracked by
the env's SRC, the agent steers) and `"slip_target_path_following"` (four slip commands, the env's path follower
steers). Both inner loops are the baselines' own on the same measured signals, so the baselines' slip targets
commanded through them are the baselines' episodes. Baselines act on torques and refuse the slip modes; scoreboards
run them on torque-mode envs beside an agent in the mode it was trained in."""

from functools import partial

import gymnasium as gym
import numpy as np
import pytest
from env_checks import random_action_trace

import envs
from agents.evaluation import rollout
from agents.scoreboard import ControllerSpec, baseline_spec, run_scoreboard
from baselines import BASELINES, make_baseline
from baselines.cornering import Conventional, LambdaMethod, LambdaMethodDYC

ENV_ID = "chassis/Cornering-v0"
NOISE = {"speed_noise_std": 0.05, "yaw_rate_noise_std": 0.01, "accel_noise_std": 0.2}
SLIP_MODES = ("slip_target", "slip_target_path_following")
#: The DYC also as a PI law: its yaw-rate integral is a state of the baseline, advanced in `command`.
DYC_PI = partial(LambdaMethodDYC, yaw_integral_gain=2.0e4)


def vector(n: int, **kwargs):
    return gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


class SlipCommands:
    """A baseline's slip targets (and, where the agent steers, its steering) as slip-mode actions."""

    name, privileged = "slip_commands", False

    def __init__(self, env, baseline_class: type):
        # The baseline's laws on a torque-mode twin of `env` (same car, preview, rates).
        self.baseline = baseline_class(vector(1, **{**env.unwrapped.config, "action_mode": "torque"}))
        self.slip_target_max = env.unwrapped.config["slip_target_max"]
        self.agent_steers = getattr(env, "single_action_space", env.action_space).shape[0] == 5
        self.angle_max = env.unwrapped.config["steer_angle_max"]

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.baseline.reset(num_envs, seed)

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        signals = self.baseline.observation.decode(obs)
        slip = self.baseline.slip_targets(signals) / self.slip_target_max
        self.baseline.command(signals)  # advances the baseline's own states (the DYC's yaw-rate integral) as it would
        if not self.agent_steers:
            return slip
        steer = np.clip(self.baseline.path_follower.steer(signals) / self.angle_max, -1.0, 1.0)
        return np.concatenate([slip, steer[:, None]], axis=1)

    def episode_done(self, done: np.ndarray) -> None:
        self.baseline.episode_done(done)


def trace(kwargs: dict, steps: int) -> list[np.ndarray]:
    return random_action_trace(vector(2, **kwargs), steps, seed=3, amplitude=0.2)


def test_torque_mode_is_the_default_and_unchanged():
    omitted = trace(NOISE, 150)
    explicit = trace({**NOISE, "action_mode": "torque", "slip_target_max": 0.3}, 150)
    for a, b in zip(omitted, explicit):
        np.testing.assert_array_equal(a, b)
    assert vector(1).unwrapped.config["action_mode"] == "torque"


@pytest.mark.parametrize("mode,width", [("torque", 5), ("slip_target", 5), ("slip_target_path_following", 4)])
def test_the_action_space_has_one_entry_per_wheel_and_one_for_the_steering_the_agent_does(mode, width):
    env = gym.make(ENV_ID, action_mode=mode)
    assert env.action_space.shape == (width,)
    assert env.observation_space.shape == gym.make(ENV_ID).observation_space.shape
    env.reset(seed=0)
    env.step(env.action_space.sample())
    with pytest.raises(ValueError):
        env.step(np.full(5 if width == 4 else 4, 0.1, np.float32))


@pytest.mark.parametrize("mode", SLIP_MODES)
@pytest.mark.parametrize("baseline_class", [Conventional, LambdaMethod, LambdaMethodDYC, DYC_PI])
@pytest.mark.parametrize("kwargs", [{"scenario": "traction"}, {"scenario": "braking"}, {"scenario": "test", **NOISE}])
def test_a_baselines_slip_targets_through_the_inner_loops_are_its_episode(mode, baseline_class, kwargs):
    """Same SRC, same steering law, same measured signals (noise, float32 observation): same episodes."""
    torque = vector(3, **kwargs)
    reference = rollout(torque, baseline_class(torque), seed=1000).metrics
    slip = vector(3, action_mode=mode, **kwargs)
    commanded = rollout(slip, SlipCommands(slip, baseline_class), seed=1000).metrics
    assert reference.keys() == commanded.keys()
    for name, value in reference.items():
        np.testing.assert_allclose(commanded[name], value, rtol=0.0, atol=1e-9, err_msg=name)


def episode_metrics(env, controller, seed: int) -> dict:
    """One episode of a single env under `controller`; its episode metrics."""
    obs, _ = env.reset(seed=seed)
    controller.reset(1)
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(controller.act(obs[None], {})[0])
        done = terminated or truncated
    controller.episode_done(np.array([True]))
    return info["episode_metrics"]


@pytest.mark.parametrize("mode", SLIP_MODES)
def test_a_second_episode_starts_the_inner_loop_afresh(mode):
    """The SRC's integrator is per episode: the same corner again after another episode is the same episode."""
    env = gym.make(ENV_ID, scenario="default", action_mode=mode)
    controller = SlipCommands(env, LambdaMethod)
    first = episode_metrics(env, controller, seed=7)
    episode_metrics(env, controller, seed=8)
    again = episode_metrics(env, controller, seed=7)
    for name, value in first.items():
        np.testing.assert_array_equal(again[name], value, err_msg=name)


def test_the_inner_loops_natural_frequency_is_the_baselines_keyword():
    """slip_control_natural_frequency = 30 rad/s is `lambda_method` with natural_frequency=30."""
    torque = vector(2, scenario="traction")
    reference = rollout(torque, LambdaMethod(torque, natural_frequency=30.0), seed=1000).metrics
    default = rollout(torque, LambdaMethod(torque), seed=1000).metrics
    slip = vector(2, scenario="traction", action_mode="slip_target_path_following", slip_control_natural_frequency=30.0)
    commanded = rollout(slip, SlipCommands(slip, LambdaMethod), seed=1000).metrics
    for name, value in reference.items():
        np.testing.assert_allclose(commanded[name], value, rtol=0.0, atol=1e-9, err_msg=name)
    assert not np.allclose(default["mean_long_accel"], reference["mean_long_accel"], rtol=0.0, atol=1e-6)


@pytest.mark.parametrize("mode", SLIP_MODES)
def test_commands_beyond_the_range_are_clipped(mode):
    """a = −3 is a = −1 (λ* = −slip_target_max), step for step."""
    observations = []
    for command in (-3.0, -1.0):
        env = gym.make(ENV_ID, scenario="braking", action_mode=mode).unwrapped
        env.reset(seed=0)
        for _ in range(20):
            obs, *_ = env.step(np.full(env.action_space.shape, command, np.float32))
        observations.append(obs)
    np.testing.assert_array_equal(observations[0], observations[1])
    np.testing.assert_array_equal(env.observation_layout.decode(obs[None])["previous_action"][0, :4], -1.0)


def test_slip_target_max_scales_the_command():
    """λ* = a·slip_target_max: a = 0.4 at 0.4 is the same episode as a = 0.8 at 0.2."""
    metrics = []
    for action, slip_target_max in ((0.4, 0.4), (0.8, 0.2)):
        env = gym.make(
            ENV_ID, scenario="braking", action_mode="slip_target_path_following", slip_target_max=slip_target_max
        )
        env.reset(seed=0)
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(np.full(4, -action, np.float32))
            done = terminated or truncated
        metrics.append(info["episode_metrics"])
    for name, value in metrics[0].items():
        np.testing.assert_allclose(metrics[1][name], value, rtol=0.0, atol=1e-12, err_msg=name)
    assert metrics[0]["completed"] == 1.0 and metrics[0]["limit_ratio"] > 0.9  # braking at λ* = −0.16


def test_the_path_follower_steers_and_the_observation_shows_its_command():
    env = gym.make(ENV_ID, scenario="traction", action_mode="slip_target_path_following").unwrapped
    obs, _ = env.reset(seed=0)
    layout = env.observation_layout
    follower = Conventional(vector(1, scenario="traction")).path_follower
    for _ in range(50):
        expected = np.clip(follower.steer(layout.decode(obs[None])) / env.config["steer_angle_max"], -1.0, 1.0)
        obs, *_ = env.step(np.zeros(4, np.float32))
        np.testing.assert_allclose(layout.decode(obs[None])["previous_action"][0, 4], expected[0], rtol=1e-6)
    assert layout.decode(obs[None])["steer"][0] > 0.05  # a left arc of 15 m: about wheelbase/R of steering


@pytest.mark.parametrize(
    "key,value",
    [
        ("action_mode", "slip"),
        ("action_mode", "path_following"),
        ("action_mode", None),
        ("slip_target_max", 0.0),
        ("slip_target_max", 0.9),
        ("slip_target_max", float("nan")),
        ("slip_target_max", "0.4"),
        ("slip_control_natural_frequency", 0.0),
        ("slip_control_natural_frequency", 1e3),
    ],
)
def test_invalid_action_keywords_are_refused_naming_them(key, value):
    with pytest.raises(ValueError, match=f"{key}=.* is invalid: expected"):
        gym.make(ENV_ID, **{key: value})


def test_the_action_keywords_are_carried_from_training_to_scoring():
    keys = envs.observation_keywords(ENV_ID)
    assert {"action_mode", "slip_target_max", "slip_control_natural_frequency"} <= set(keys)
    trained = envs.observation_overrides(ENV_ID, {"action_mode": "slip_target_path_following", "slip_target_max": 0.2})
    assert (trained["action_mode"], trained["slip_target_max"]) == ("slip_target_path_following", 0.2)
    assert envs.observation_overrides(ENV_ID, {"scenario": "test"})["action_mode"] == "torque"


@pytest.mark.parametrize("mode", SLIP_MODES)
def test_every_baseline_and_a_residual_refuse_a_slip_mode_env(mode):
    from agents.residual import ResidualSpec, ResidualVectorEnv

    vec = vector(1, action_mode=mode)
    for name in BASELINES[ENV_ID]:
        with pytest.raises(ValueError, match=f"baseline '{name}' acts on wheel torques and steering: build the env"):
            make_baseline(ENV_ID, name, vec)
    with pytest.raises(ValueError, match="acts on wheel torques and steering"):
        ResidualVectorEnv(vec, ENV_ID, ResidualSpec("lambda_method", 0.1))


def test_a_scoreboard_runs_baselines_in_torque_mode_beside_a_slip_mode_agent():
    kwargs = {"action_mode": "slip_target_path_following"}
    agent = ControllerSpec("agent", lambda venv: SlipCommands(venv, LambdaMethod))
    board = run_scoreboard(ENV_ID, [baseline_spec(ENV_ID, "lambda_method"), agent], 3, 1000, kwargs, record=False)
    baseline, commanded = board.scores
    assert baseline.env_overrides == {"action_mode": "torque"} and commanded.env_overrides == {}
    plain = run_scoreboard(ENV_ID, [baseline_spec(ENV_ID, "lambda_method")], 3, 1000, {}, record=False)
    assert plain.scores[0].env_overrides == {}
    for name, value in plain.scores[0].result.metrics.items():
        np.testing.assert_array_equal(baseline.result.metrics[name], value)
        np.testing.assert_allclose(commanded.result.metrics[name], value, rtol=0.0, atol=1e-9)
