"""Agents with memory and the sb3-contrib algorithms: a frame-stacking agent and an LSTM agent are scored
with the memory they were trained with (agents.sb3.AgentController), every algorithm's model file loads
as its own class, and train.py trains and scores both kinds of memory end to end on a tiny budget."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3.common.vec_env import VecFrameStack

import evaluate
import train
from agents.cli import ALGORITHM_NAMES
from agents.sb3 import ALGORITHMS, AgentController, ConfigError, build_model, frame_stack, load_agent, make_vec_env

ENV = "chassis/Traction-v0"
TINY = {"duration": 0.1}


def test_the_cli_names_every_algorithm():
    assert tuple(ALGORITHMS) == ALGORITHM_NAMES


class Recorder:
    """A stand-in policy: records what it is fed, answers zeros."""

    def __init__(self, width: int):
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (width,))
        self.fed: list[np.ndarray] = []

    def predict(self, obs, deterministic=True):
        self.fed.append(np.array(obs))
        return np.zeros((obs.shape[0], 2)), None


def test_the_controller_stacks_frames_as_vec_frame_stack_does():
    """The same episodes (two of them end early) through SB3's VecFrameStack and through the controller's
    own stacking: the policy is fed the same arrays at every step, so a frame-stacking agent is scored on
    what it was trained on."""
    n, k = 3, 4
    venv = make_vec_env(ENV, n, 7, TINY)
    stacked = VecFrameStack(venv, k)
    model = Recorder(k * venv.observation_space.shape[0])
    controller = AgentController("stacked", model, None, 10.0, 1e-8)
    controller.reset(n)
    obs = stacked.reset()
    actions = np.random.default_rng(0).uniform(-1, 1, (80, n, 2))
    ended = 0
    single = obs[:, -venv.observation_space.shape[0] :]
    for action in actions:
        controller.act(single.astype(np.float64), {})
        np.testing.assert_allclose(model.fed[-1], obs, rtol=0, atol=1e-7)
        obs, _, dones, _ = stacked.step(action)
        single = obs[:, -venv.observation_space.shape[0] :]
        controller.episode_done(dones)
        ended += int(dones.sum())
    assert ended >= n  # episodes of 0.1 s end within the 80 steps: the reset rows were compared too


def test_a_stacked_agent_refuses_an_env_of_another_width():
    controller = AgentController("stacked", Recorder(10), None, 10.0, 1e-8)
    controller.reset(2)
    with pytest.raises(ValueError, match="width 10, not a multiple of the env's 3"):
        controller.act(np.zeros((2, 3)), {})


@pytest.mark.parametrize("value", [0, 65, 2.0, True, "4"])
def test_a_bad_frame_stack_is_a_config_error(value):
    with pytest.raises(ConfigError, match="frame_stack"):
        frame_stack({"frame_stack": value})


def lstm_model():
    venv = make_vec_env(ENV, 2, 0, TINY)
    hyperparams = {"n_steps": 16, "batch_size": 32, "policy_kwargs": "dict(lstm_hidden_size=8, net_arch=[8])"}
    return build_model("ppo_lstm", venv, hyperparams, 0, "cpu", None), venv


def test_an_lstm_agent_keeps_its_state_per_row_and_forgets_it_at_an_episode_end():
    model, venv = lstm_model()
    rng = np.random.default_rng(1)
    stream = rng.normal(size=(12, 1, venv.observation_space.shape[0]))
    controller = AgentController("lstm", model, None, 10.0, 1e-8)
    controller.reset(2)
    both = [controller.act(np.concatenate([o, o]), {}) for o in stream[:6]]
    # Row 0 ends its episode: from now on it must act as a fresh controller does on the same inputs.
    controller.episode_done(np.array([True, False]))
    fresh = AgentController("lstm", model, None, 10.0, 1e-8)
    fresh.reset(1)
    after = [controller.act(np.concatenate([o, o]), {}) for o in stream[6:]]
    for a, o in zip(after, stream[6:]):
        np.testing.assert_allclose(a[0], fresh.act(o, {})[0], atol=1e-6)
    # Row 1 carried its state on: it acts otherwise than row 0 (memory matters on this stream).
    assert not np.allclose(np.stack(after)[:, 0], np.stack(after)[:, 1], atol=1e-6)
    assert np.allclose(both[0][0], both[0][1])


@pytest.mark.parametrize("algo", ALGORITHM_NAMES)
def test_every_algorithm_loads_as_itself(algo, tmp_path):
    venv = make_vec_env(ENV, 2, 0, TINY)
    small = {"ppo": {"n_steps": 16, "batch_size": 32}, "ppo_lstm": {"n_steps": 16, "batch_size": 32}}
    model = build_model(algo, venv, {**small.get(algo, {"buffer_size": 100})}, 0, "cpu", None)
    model.save(tmp_path / "model.zip")
    agent = load_agent(algo, tmp_path)
    assert type(agent.model) is ALGORITHMS[algo]
    assert agent.act(np.zeros((2, venv.observation_space.shape[0])), {}).shape == (2, 2)


def config_file(path: Path, algo: str, entry: dict) -> str:
    path.write_text(yaml.safe_dump({ENV: entry}))
    return str(path)


# The two kinds of memory end to end (TQC and CrossQ train through the same off-policy path as SAC, whose CLI tests
# are in test_cli.py; their models build, save, load and act in test_every_algorithm_loads_as_itself).
TINY_ENTRIES = {
    "ppo_lstm": {"n_envs": 8, "n_steps": 32, "batch_size": 64, "policy_kwargs": "dict(lstm_hidden_size=8)"},
    "ppo": {"n_envs": 8, "n_steps": 32, "batch_size": 64, "frame_stack": 3, "normalize": True},
}


@pytest.mark.parametrize("algo", list(TINY_ENTRIES))
def test_train_trains_and_scores_each_algorithm(algo, tmp_path):
    """One command trains, evaluates periodically and scores: the run's agent (memory included) beside the
    baselines; the frame-stacked PPO is normalised below its stack, as rl-zoo does."""
    conf = config_file(tmp_path / "conf.yml", algo, TINY_ENTRIES[algo])
    budget = ["-n", "512", "--eval-freq", "256", "--eval-episodes", "2", "--score-episodes", "2"]
    args = ["--algo", algo, "-c", conf, "-f", str(tmp_path / "logs"), "--env-kwargs", "duration:0.1", *budget]
    assert train.main(args) == 0
    run = tmp_path / "logs" / algo / "chassis_Traction-v0_1"
    assert algo in (run / "scoreboard" / "scoreboard.md").read_text()
    agent = load_agent(algo, run)
    assert type(agent.model) is ALGORITHMS[algo]
    width = 8 * TINY_ENTRIES[algo].get("frame_stack", 1)
    assert agent.model.observation_space.shape == (width,)
    assert (agent.obs_rms is not None) == ("normalize" in TINY_ENTRIES[algo])
    # evaluate.py (and through it the leaderboard and the search) scores the run folder with its memory too
    out = tmp_path / "evaluated"
    scoring = ["--agent", f"{algo}={run}", "--controllers", "src", "--episodes", "2", "--no-plots", "--out", str(out)]
    assert evaluate.main(["--env-kwargs", "duration:0.1", *scoring]) == 0
    assert algo in (out / "scoreboard.md").read_text()
