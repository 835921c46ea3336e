"""SB3 glue: the VecEnv adapter over the native vector env, PPO/SAC training, agent loading."""

import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecNormalize

from agents.evaluation import rollout
from agents.sb3 import (
    SPURIOUS_N_STEP_WARNING,
    AgentController,
    ConfigError,
    build_model,
    load_agent,
    load_hyperparams,
    load_model,
    make_vec_env,
    normalize_kwargs,
    save_agent,
)
from agents.vec_env import SB3VecEnv

ENV_ID = "chassis/Traction-v0"


def test_adapter_maps_final_obs_and_truncation():
    vector_env = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", duration=0.02)
    venv = SB3VecEnv(vector_env)
    venv.seed(4)
    obs = venv.reset()
    assert obs.shape == (3, 8)
    for step in range(10):
        venv.step_async(np.ones((3, 2)))
        obs, rewards, dones, infos = venv.step_wait()
        if dones.any():
            break
    assert step == 9 and dones.all()  # 0.02 s at 500 Hz = 10 steps
    for i, info in enumerate(infos):
        assert info["TimeLimit.truncated"] is True
        assert info["terminal_observation"].shape == (8,)
        assert not np.array_equal(info["terminal_observation"], obs[i])  # obs is already the reset one
        assert set(info["episode_metrics"]) >= {"mean_accel", "limit_ratio"}


def test_adapter_seeding_matches_native_seeds():
    venv = SB3VecEnv(gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point"))
    venv.seed(9)
    native = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    np.testing.assert_array_equal(venv.reset(), native.reset(seed=9)[0])


def test_adapter_rejects_next_step_autoreset():
    sync = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="sync")
    with pytest.raises(ValueError, match="same-step"):
        SB3VecEnv(sync)


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_short_training_and_reload_through_the_adapter(algo, tmp_path):
    venv = VecNormalize(make_vec_env(ENV_ID, 8, seed=0, env_kwargs={"duration": 0.2}), norm_reward=False)
    if algo == "ppo":
        model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    else:
        model = SAC(
            "MlpPolicy", venv, learning_starts=64, batch_size=64, train_freq=1, gradient_steps=1, seed=0, device="cpu"
        )
    model.learn(600)
    assert model.num_timesteps >= 600
    save_agent(model, venv, tmp_path)
    agent = load_agent(algo, tmp_path)
    eval_env = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", duration=0.2)
    result = rollout(eval_env, agent, seed=0)
    assert np.all(np.isfinite(result.metrics["mean_accel"]))
    # The loaded controller applies the frozen normalisation exactly like VecNormalize.
    obs = eval_env.reset(seed=1)[0]
    expected, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    np.testing.assert_allclose(agent.act(obs, {}), expected, rtol=1e-5)


def test_a_model_with_n_step_returns_loads_them_back_without_the_spurious_warning(tmp_path):
    """SB3 warns on loading a saved n-step model that its n_steps is ignored; the loaded buffer keeps both the
    n-step length and the discount (what a resumed run trains on), so load_model drops exactly that warning."""
    venv = make_vec_env(ENV_ID, 2, seed=0, env_kwargs={"duration": 0.2})
    SAC("MlpPolicy", venv, n_steps=4, gamma=0.97, buffer_size=1000, seed=0, device="cpu").save(tmp_path / "model")
    with pytest.warns(UserWarning, match=SPURIOUS_N_STEP_WARNING):  # the filter matches what SB3 says
        SAC.load(tmp_path / "model.zip", env=venv, device="cpu")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model = load_model(SAC, tmp_path / "model.zip", env=venv, device="cpu")
    buffer = model.replay_buffer
    assert type(buffer).__name__ == "NStepReplayBuffer" and (buffer.n_steps, buffer.gamma) == (4, 0.97)


def test_hyperparameter_files(tmp_path):
    for algo, env_id in (("ppo", ENV_ID), ("sac", "chassis/PreviewSuspension-v0")):
        entry = load_hyperparams(algo, env_id)
        assert entry["n_envs"] >= 16 and entry["policy"] == "MlpPolicy"
    with pytest.raises(ConfigError, match="no entry for 'chassis/Unknown-v0'$"):
        load_hyperparams("ppo", "chassis/Unknown-v0")
    fallback = tmp_path / "fallback.yml"  # a user's file may still have rl-zoo's `default:` entry
    fallback.write_text("default: {n_envs: 3}\n")
    assert load_hyperparams("ppo", "chassis/Unknown-v0", fallback) == {"n_envs": 3}
    bad = tmp_path / "bad.yml"
    bad.write_text("chassis/Traction-v0: {n_envs: [1,\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_hyperparams("ppo", ENV_ID, bad)
    with pytest.raises(ConfigError, match="does not exist"):
        load_hyperparams("ppo", ENV_ID, tmp_path / "missing.yml")
    assert normalize_kwargs("{'norm_obs': True, 'norm_reward': False}") == {"norm_obs": True, "norm_reward": False}
    assert normalize_kwargs(True) == {} and normalize_kwargs(False) is None


def test_a_linear_schedule_falls_to_zero_over_the_run_and_survives_a_reload(tmp_path):
    """rl-zoo's lin_<start>: the optimiser's rate follows start · progress_remaining; the saved model keeps it."""
    venv = make_vec_env(ENV_ID, 4, seed=0, env_kwargs={"duration": 0.2})
    hyperparams = {"n_steps": 16, "batch_size": 32, "n_epochs": 1, "learning_rate": "lin_1e-3", "clip_range": "lin_0.2"}
    model = build_model("ppo", venv, hyperparams, seed=0, device="cpu", tensorboard_log=None)
    model.learn(128)  # two rollouts of 64: their updates at progress_remaining 0.5 and 0
    assert model.policy.optimizer.param_groups[0]["lr"] == 0.0  # a constant 1e-3 would still be there
    assert model.lr_schedule(0.25) == pytest.approx(2.5e-4) and model.clip_range(0.25) == pytest.approx(0.05)
    model.save(tmp_path / "model")
    assert PPO.load(tmp_path / "model.zip", device="cpu").lr_schedule(0.5) == pytest.approx(5e-4)
    constant = build_model(
        "ppo", venv, {"n_steps": 16, "learning_rate": "3e-4"}, seed=0, device="cpu", tensorboard_log=None
    )
    assert constant.lr_schedule(0.1) == pytest.approx(3e-4)  # YAML reads 3e-4 without a dot as a string


@pytest.mark.parametrize("value", ["lin_", "lin_fast", "lin_-3e-4", "lin_nan", "linear_3e-4", "0"])
def test_a_malformed_schedule_is_refused_naming_the_key(value):
    venv = make_vec_env(ENV_ID, 2, seed=0, env_kwargs={"duration": 0.2})
    with pytest.raises(ConfigError, match=f"learning_rate '{value}' is invalid: expected a positive number or lin_"):
        build_model("ppo", venv, {"learning_rate": value}, seed=0, device="cpu", tensorboard_log=None)


def test_missing_model_file_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_agent("x", tmp_path / "nothing.zip")


class LinearPolicy:
    """A stand-in model whose action is a fixed linear map of what it is fed (the normalised observation)."""

    def __init__(self, weights: np.ndarray):
        self.weights = weights
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (len(weights),), np.float32)
        self.fed: np.ndarray | None = None

    def predict(self, obs: np.ndarray, deterministic: bool = True):
        self.fed = np.array(obs)
        return obs @ self.weights[:, None], None


def trained_statistics() -> RunningMeanStd:
    """Running statistics as VecNormalize keeps them, over training where the middle entry never moved."""
    rng = np.random.default_rng(0)
    stats = RunningMeanStd(shape=(3,))
    for _ in range(200):
        batch = np.column_stack([rng.normal(0.5, 0.3, 64), np.full(64, 0.2), rng.normal(0.0, 0.01, 64)])
        stats.update(batch)
    return stats


def test_an_input_training_held_constant_is_fed_its_training_value():
    """A test set that moves an entry the training never varied (Cornering-v0's farthest preview point, a
    fixed-speed scenario's speed) leaves the action as at the training value, where the frozen normalisation
    alone would feed the policy ±10; entries that varied, the least varying included, normalise as in training."""
    stats = trained_statistics()
    agent = AgentController("a", LinearPolicy(np.array([1.0, 1.0, 1.0])), stats, 10.0, 1e-8)
    assert agent.constant_inputs.tolist() == [False, True, False]
    training_like = np.array([[0.8, 0.2, 0.005], [0.1, 0.2, -0.02]])
    moved = training_like.copy()
    moved[:, 1] = 0.35
    np.testing.assert_array_equal(agent.act(moved, {}), agent.act(training_like, {}))
    plain = np.clip((training_like - stats.mean) / np.sqrt(stats.var + 1e-8), -10.0, 10.0)
    agent.act(training_like, {})
    assert np.abs(plain[:, 1]).max() < 1e-4  # what training fed: about 0
    np.testing.assert_array_equal(agent.model.fed[:, 1], 0.0)
    np.testing.assert_allclose(agent.model.fed[:, [0, 2]], plain[:, [0, 2]], rtol=1e-6)  # 0.01 std: live, not held
    shifted = training_like + np.array([0.3, 0.0, 0.0])
    assert not np.allclose(agent.act(shifted, {}), agent.act(training_like, {}))


def test_an_agent_without_normalisation_holds_nothing():
    agent = AgentController("a", LinearPolicy(np.array([1.0, 2.0])), None, 10.0, 1e-8)
    assert agent.constant_inputs is None
    np.testing.assert_array_equal(agent.act(np.array([[1.0, 3.0]]), {}), [[7.0]])


class ZeroSlipPolicy:
    """A stand-in Cornering-v0 agent in `slip_target_path_following`: zero slip targets, the env steers."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (31,), np.float32)

    def predict(self, obs: np.ndarray, deterministic: bool = True):
        return np.zeros((len(obs), 4)), None


def cornering_venv(scenario: str) -> Any:
    return gym.make_vec(
        "chassis/Cornering-v0",
        num_envs=8,
        vectorization_mode="vector_entry_point",
        scenario=scenario,
        action_mode="slip_target_path_following",
    )


def test_input_shift_finds_the_preview_point_a_test_set_moves_beyond_training():
    """tools.input_shift on an agent whose statistics come from `default` (as VecNormalize keeps them): on
    `default` nothing reaches the clip; on `test` the 12 m preview point does, in a block held."""
    from tools.input_shift import input_shift

    venv, stats = cornering_venv("default"), RunningMeanStd(shape=(31,))
    obs, _ = venv.reset(seed=500)
    for _ in range(1500):  # every episode's first 3 s, autoresets included
        stats.update(obs)
        obs, *_ = venv.step(np.zeros((8, 4)))
    agent = AgentController("zero", ZeroSlipPolicy(), stats, 10.0, 1e-8)
    on_default = {s.block: s for s in input_shift(agent, cornering_venv("default"), 1000)}
    on_test = {s.block: s for s in input_shift(agent, cornering_venv("test"), 2000)}
    assert on_default["curvature_preview"].held and not on_default["forward_velocity"].held
    assert max(s.at_clip for s in on_default.values()) == 0.0
    assert on_test["curvature_preview"].at_clip > 0.05 and on_test["curvature_preview"].largest > 1e3
    assert on_test["forward_velocity"].at_clip == 0.0
    with pytest.raises(ValueError, match="without observation normalisation"):
        input_shift(AgentController("raw", ZeroSlipPolicy(), None, 10.0, 1e-8), venv, 0)


def test_input_shift_cli_measures_a_frame_stacked_run_and_refuses_bad_input(tmp_path, capsys):
    """`python -m tools.input_shift` on a run train.py wrote (normalised below a 3-frame stack): a table of every
    block on the env it was trained on; a missing run, no episodes or an unknown keyword: one line, exit 2."""
    import yaml

    import train
    from tools.input_shift import main

    conf = tmp_path / "conf.yml"
    entry = {"n_envs": 8, "n_steps": 32, "batch_size": 64, "frame_stack": 3, "normalize": True}
    conf.write_text(yaml.safe_dump({ENV_ID: entry}))
    budget = ["-n", "512", "--eval-freq", "0", "--score-episodes", "0", "--no-progress"]
    assert train.main(["-c", str(conf), "-f", str(tmp_path / "logs"), "--env-kwargs", "duration:0.1", *budget]) == 0
    run = tmp_path / "logs" / "ppo" / "chassis_Traction-v0_1"
    capsys.readouterr()
    assert main(["--agent", str(run), "--episodes", "2", "--seed", "7", "--env-kwargs", "duration:0.1"]) == 0
    out = capsys.readouterr().out
    assert "2 episodes from seed 7" in out
    names = [block.name for block in gym.make(ENV_ID).unwrapped.observation_layout.blocks]
    assert [line.split("`")[1] for line in out.splitlines() if line.startswith("| `")] == names
    for bad in (["--agent", str(tmp_path / "none")], ["--agent", str(run), "--episodes", "0"]):
        with pytest.raises(SystemExit) as stop:
            main(bad)
        assert stop.value.code == 2
        assert capsys.readouterr().err.count("\n") == 1
    with pytest.raises(SystemExit) as stop:
        main(["--agent", str(run), "--episodes", "2", "--env-kwargs", "no_such_keyword:1"])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and err.count("\n") == 1 and "no_such_keyword" in err


def test_hidden_observations_resolve_to_the_named_blocks_columns_or_refuse():
    from agents.sb3 import hidden_columns, hidden_observations

    layout = gym.make(ENV_ID).unwrapped.observation_layout
    names = tuple(block.name for block in layout.blocks)
    first, last = names[0], names[-1]
    columns = hidden_columns(ENV_ID, {}, (last, first))
    wanted = [*range(layout.slice(last).start, layout.slice(last).stop), layout.slice(first).start]
    assert columns.tolist() == wanted
    assert hidden_columns(ENV_ID, {}, ()).size == 0
    assert hidden_observations({}) == () and hidden_observations({"hidden_observations": [first]}) == (first,)
    for bad in ("speed", [first, first], [1]):
        with pytest.raises(ConfigError, match="hidden_observations"):
            hidden_observations({"hidden_observations": bad})
    with pytest.raises(ConfigError, match=f"not observation blocks of {ENV_ID}.*{first}"):
        hidden_columns(ENV_ID, {}, ("no_such_block",))


def test_hidden_observations_reach_the_policy_as_zero_in_training_and_scoring():
    """The training wrapper zeroes the columns in every observation SB3 sees (the terminal ones it bootstraps
    from included); the agent controller zeroes the same columns of the raw observation before normalising."""
    from agents.sb3 import HiddenObservations, hidden_columns

    columns = hidden_columns(ENV_ID, {}, ("speed",))
    raw = make_vec_env(ENV_ID, 3, 4, {"duration": 0.02})
    venv = make_vec_env(ENV_ID, 3, 4, {"duration": 0.02}, hidden=("speed",))
    assert isinstance(venv, HiddenObservations)
    raw_obs, obs = raw.reset(), venv.reset()
    assert np.abs(raw_obs[:, columns]).min() > 0  # the speed a sensor reads
    np.testing.assert_array_equal(obs[:, columns], 0.0)
    others = np.setdiff1d(np.arange(obs.shape[1]), columns)
    np.testing.assert_array_equal(obs[:, others], raw_obs[:, others])
    for _ in range(10):
        obs, _, dones, infos = venv.step(np.ones((3, 2)))
    assert dones.all()
    np.testing.assert_array_equal(obs[:, columns], 0.0)
    for info in infos:
        assert np.abs(info["terminal_observation"][others]).max() > 0
        np.testing.assert_array_equal(info["terminal_observation"][columns], 0.0)
    agent = AgentController("a", LinearPolicy(np.array([1.0, 2.0, 3.0])), None, 10.0, 1e-8, np.array([1]))
    np.testing.assert_array_equal(agent.act(np.array([[1.0, 5.0, 1.0]]), {}), [[4.0]])


def test_a_run_with_hidden_observations_is_scored_without_them(tmp_path, capsys):
    """train.py records the entry's hidden blocks; the loaded agent hides them again, and its normalisation saw
    them constant. An unknown block is refused before training: one line, exit 2."""
    import yaml

    import evaluate
    import train

    conf = tmp_path / "conf.yml"
    entry = {"n_envs": 8, "n_steps": 32, "batch_size": 64, "normalize": True, "hidden_observations": ["speed"]}
    conf.write_text(yaml.safe_dump({ENV_ID: entry}))
    budget = ["-n", "512", "--eval-freq", "256", "--eval-episodes", "2", "--score-episodes", "0", "--no-progress"]
    args = ["-c", str(conf), "-f", str(tmp_path / "logs"), "--env-kwargs", "duration:0.1", *budget]
    assert train.main(args) == 0
    run = tmp_path / "logs" / "ppo" / "chassis_Traction-v0_1"
    for model in (run, run / "best_model.zip"):
        agent = load_agent("a", model)
        speed = hidden_columns_of_traction()
        assert agent.hidden.tolist() == speed.tolist() and agent.constant_inputs[speed].all()
        assert agent.obs_rms.var[speed] * agent.obs_rms.count < 1e-3
    out = tmp_path / "scores"
    evaluate_args = ["--agent", f"a={run}", "--controllers", "none", "--episodes", "2", "--no-plots"]
    assert evaluate.main(["--env-kwargs", "duration:0.1", "--out", str(out), *evaluate_args]) == 0
    assert (out / "scoreboard.csv").is_file()
    entry["hidden_observations"] = ["speed", "no_such_block"]
    conf.write_text(yaml.safe_dump({ENV_ID: entry}))
    capsys.readouterr()
    assert train.main(["-c", str(conf), "-f", str(tmp_path / "other"), *budget]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no_such_block" in err
    assert not list((tmp_path / "other").rglob("*.zip"))


def test_the_periodic_evaluation_hides_the_blocks_without_normalisation_too(tmp_path):
    """Without VecNormalize nothing else would hold a hidden block: the best model's recorded evaluation return is
    what the loaded agent, hiding the same columns, scores on the evaluation episodes; seeing them, it scores
    otherwise. A config.yml whose env cannot be built is refused naming the file."""
    import yaml

    import train
    from agents.scoreboard import make_eval_env

    conf = tmp_path / "conf.yml"
    entry = {"n_envs": 8, "n_steps": 32, "batch_size": 64, "hidden_observations": ["speed", "wheel_speed"]}
    conf.write_text(yaml.safe_dump({ENV_ID: entry}))
    budget = ["-n", "512", "--eval-freq", "256", "--eval-episodes", "4", "--score-episodes", "0", "--no-progress"]
    assert train.main(["-c", str(conf), "-f", str(tmp_path / "logs"), "--env-kwargs", "duration:0.1", *budget]) == 0
    run = tmp_path / "logs" / "ppo" / "chassis_Traction-v0_1"
    recorded = yaml.safe_load((run / "best.yml").read_text())["mean_return"]
    agent = load_agent("a", run / "best_model.zip")
    from agents.sb3 import hidden_columns

    assert (
        agent.obs_rms is None and agent.hidden.tolist() == hidden_columns(ENV_ID, {}, ("speed", "wheel_speed")).tolist()
    )
    venv = make_eval_env(ENV_ID, 4, {"duration": 0.1})
    assert np.mean(rollout(venv, agent, seed=train.EVAL_SEED).returns) == pytest.approx(recorded, rel=1e-9)
    agent.hidden = np.zeros(0, dtype=np.intp)
    assert np.mean(rollout(venv, agent, seed=train.EVAL_SEED).returns) != pytest.approx(recorded, rel=1e-6)
    config = yaml.safe_load((run / "config.yml").read_text())
    (run / "config.yml").write_text(yaml.safe_dump({**config, "env": "chassis/Nope-v0"}))
    with pytest.raises(ValueError, match=r"config.yml: env 'chassis/Nope-v0'"):
        load_agent("a", run)


def hidden_columns_of_traction() -> np.ndarray:
    layout = gym.make(ENV_ID).unwrapped.observation_layout
    return np.arange(layout.slice("speed").start, layout.slice("speed").stop)
