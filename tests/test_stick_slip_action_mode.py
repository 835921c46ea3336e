"""StickSlip-v0's action modes: `"force"` (the default, the force / force_limit) and `"force_rate"` (the force's rate
of change / force_rate_max, integrated by the env: the velocity form of a digital servo). The baselines command the
force and refuse the rate mode; scoreboards run them in force mode beside a rate-mode agent."""

import gymnasium as gym
import numpy as np
import pytest

import envs
from agents.scoreboard import ControllerSpec, baseline_spec, run_scoreboard
from baselines import BASELINES, make_baseline

ENV_ID = "chassis/StickSlip-v0"
SHORT = {"moves": 2, "move_length": (0.01, 0.05), "move_duration": 0.08, "dwell_time": 0.06}


def vector(n: int, **kwargs):
    return gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", **{**SHORT, **kwargs})


def pid_episode(seed: int) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray], dict]:
    """The `pid` baseline in force mode: its clipped forces, the observations, the rewards and the metrics."""
    vec = vector(2)
    pid = make_baseline(ENV_ID, "pid", vec)
    obs, info = vec.reset(seed=seed)
    pid.reset(2, seed)
    forces, observations, rewards = [], [obs], []
    while True:
        action = np.clip(pid.act(obs, info), -1.0, 1.0)
        obs, reward, terminated, truncated, info = vec.step(action)
        forces.append(action)
        observations.append(obs)
        rewards.append(reward)
        if (terminated | truncated).any():
            assert (terminated | truncated).all()  # moves and dwells of fixed durations
            return forces, observations, rewards, info["final_info"]["episode_metrics"]


def test_a_force_trajectory_commanded_as_its_rate_is_the_same_episode():
    """a_k = (u_k − u_(k−1)) / (force_rate_max·dt / force_limit) reproduces the force-mode episode: observation
    (whose previous_action is the force command in both modes), reward and metrics."""
    forces, observations, rewards, metrics = pid_episode(seed=11)
    vec = vector(2, action_mode="force_rate", force_rate_max=1e6)
    step = 1e6 / 1000 / 100  # force_rate_max · dt / force_limit: a = 1 changes u by 10 force limits
    obs, _ = vec.reset(seed=11)
    np.testing.assert_array_equal(obs, observations[0])
    previous = np.zeros((2, 1))
    for k, force in enumerate(forces):
        obs, reward, terminated, truncated, info = vec.step((force - previous) / step)
        previous = force
        np.testing.assert_allclose(obs, observations[k + 1], rtol=0.0, atol=1e-9)
        np.testing.assert_allclose(reward, rewards[k], rtol=0.0, atol=1e-12)
    assert (terminated | truncated).all()
    for name, value in metrics.items():
        np.testing.assert_allclose(info["final_info"]["episode_metrics"][name], value, rtol=1e-9, atol=1e-12)


def test_a_held_full_rate_ramps_at_force_rate_max_to_the_force_limit_and_a_new_episode_starts_at_zero():
    env = gym.make(ENV_ID, action_mode="force_rate", force_rate_max=5000.0, **SHORT)  # 5 N per 1 ms period
    env.reset(seed=0)
    commands = [env.step(np.ones(1, dtype=np.float32))[0][-1] for _ in range(25)]
    np.testing.assert_allclose(commands[:19], 0.05 * np.arange(1, 20), atol=1e-12)  # in units of force_limit
    np.testing.assert_array_equal(commands[19:], 1.0)  # clipped at 100 N
    assert env.unwrapped.task.trace_signals()["force"][0] == 100.0
    env.step(np.full(1, -1.0, dtype=np.float32))
    assert env.unwrapped.task.episode.previous_action[0, 0] == pytest.approx(0.95)
    obs, _ = env.reset(seed=1)
    assert obs[-1] == 0.0
    assert env.step(np.full(1, 0.5, dtype=np.float32))[0][-1] == pytest.approx(0.025)


def test_the_effort_penalty_charges_the_force_not_the_rate():
    env = gym.make(ENV_ID, action_mode="force_rate", **SHORT)  # 2 N per period
    env.reset(seed=0)
    for k in range(1, 4):
        _, _, _, _, info = env.step(np.ones(1, dtype=np.float32))
        assert info["reward_effort"] == pytest.approx(-1e-3 * (0.02 * k) ** 2)


def test_invalid_action_keywords_are_refused_naming_them():
    with pytest.raises(ValueError, match="action_mode='torque' is invalid"):
        gym.make(ENV_ID, action_mode="torque")
    with pytest.raises(ValueError, match="force_rate_max"):
        gym.make(ENV_ID, force_rate_max=0.0)


def test_the_action_keywords_are_carried_from_training_to_scoring():
    """What evaluate.py and the leaderboard rebuild an agent's env with: the keywords where its training env's
    resolved values differ from the scoring env's (here the default's force mode)."""
    assert envs.observation_keywords(ENV_ID) == ("action_mode", "force_rate_max")
    trained = envs.observation_overrides(ENV_ID, {"action_mode": "force_rate", "force_rate_max": 500.0})
    scoring = envs.observation_overrides(ENV_ID, {"scenario": "test"})
    assert scoring == {"action_mode": "force", "force_rate_max": 2000.0}
    assert {key: value for key, value in trained.items() if scoring[key] != value} == trained


def test_every_baseline_and_residual_refuses_a_force_rate_env():
    from agents.residual import ResidualSpec, ResidualVectorEnv

    vec = vector(1, action_mode="force_rate")
    for name in BASELINES[ENV_ID]:
        with pytest.raises(ValueError, match=f"baseline '{name}' acts on the actuator force: build the env with "):
            make_baseline(ENV_ID, name, vec)
    with pytest.raises(ValueError, match="action_mode='force'"):
        ResidualVectorEnv(vec, ENV_ID, ResidualSpec("pid", 0.05))


class Hold:
    """A rate-mode controller that commands no change: the force stays 0."""

    name, privileged = "hold", False

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        pass

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        return np.zeros((obs.shape[0], 1))

    def episode_done(self, done: np.ndarray) -> None:
        pass


def test_a_scoreboard_runs_baselines_in_force_mode_beside_a_force_rate_agent():
    board = run_scoreboard(
        ENV_ID,
        [baseline_spec(ENV_ID, "pid"), ControllerSpec("hold", lambda venv: Hold())],
        2,
        1000,
        {**SHORT, "action_mode": "force_rate"},
        record=False,
    )
    pid, hold = board.scores
    assert pid.env_overrides == {"action_mode": "force"} and hold.env_overrides == {}
    plain = run_scoreboard(ENV_ID, [baseline_spec(ENV_ID, "pid")], 2, 1000, SHORT, record=False)
    np.testing.assert_array_equal(
        pid.result.metrics["dwell_error_um"], plain.scores[0].result.metrics["dwell_error_um"]
    )
    np.testing.assert_array_equal(hold.result.metrics["control_effort"], 0.0)
