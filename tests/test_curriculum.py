"""Curricula (agents/curriculum.py): train.py trains each stage on its own env keywords, then the run's own."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import train
from agents import curriculum as curriculum_module
from agents.curriculum import STAGE_SEED_STRIDE, CurriculumError, Stage, parse_curriculum, stage_at, stage_kwargs

ENV = "chassis/Traction-v0"
TINY_PPO = {"n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 1, "normalize": True}
# Rollouts of 2 × 64 = 128 timesteps: stage 0 (duration 0.3 s) trains [0, 256), stage 1 (0.2 s) [256, 512), the
# run's own task (0.1 s, from the command line) from 512 on.
STAGES = [{"timesteps": 256, "env_kwargs": {"duration": 0.3}}, {"timesteps": 256, "env_kwargs": {"duration": 0.2}}]


def test_stages_accumulate_their_timesteps_and_lay_their_keywords_over_the_runs():
    stages = parse_curriculum(STAGES)
    assert stages == (Stage(256, {"duration": 0.3}), Stage(512, {"duration": 0.2}))
    assert [stage_at(stages, t) for t in (0, 255, 256, 511, 512, 10**9)] == [0, 0, 1, 1, 2, 2]
    run = {"duration": 0.1, "surface": "snow"}
    assert stage_kwargs(stages, 0, run) == {"duration": 0.3, "surface": "snow"}
    assert stage_kwargs(stages, 2, run) == run
    assert parse_curriculum(None) == ()


@pytest.mark.parametrize(
    "value, message",
    [
        ({"timesteps": 1}, "must be a list"),
        ([], "must be a list of 1 to 9"),
        ([{"timesteps": 10}], "exactly the keys timesteps and env_kwargs"),
        ([{"timesteps": 10, "env_kwargs": {"duration": 1.0}, "seed": 3}], "exactly the keys"),
        ([{"timesteps": 0, "env_kwargs": {"duration": 1.0}}], "timesteps must be a positive count"),
        ([{"timesteps": True, "env_kwargs": {"duration": 1.0}}], "timesteps must be a positive count"),
        ([{"timesteps": 10, "env_kwargs": {}}], "env_kwargs must be a non-empty mapping"),
        ([{"timesteps": 10, "env_kwargs": "duration"}], "env_kwargs must be a non-empty mapping"),
    ],
)
def test_a_malformed_curriculum_is_refused_with_its_stage_named(value, message):
    with pytest.raises(CurriculumError, match=message):
        parse_curriculum(value)


def conf_file(path: Path, entry: dict, env_id: str = ENV) -> str:
    path.write_text(yaml.safe_dump({env_id: entry}))
    return str(path)


class StageLog(list):
    """(timesteps, the training env's duration) at the start of training and of every collection, after the
    curriculum's check; `model`: the model trained last."""

    model = None

    def __init__(self) -> None:
        super().__init__()
        self.statistics: list = []  # the model's VecNormalize at each entry


@pytest.fixture
def stage_log(monkeypatch):
    log = StageLog()

    def spying(stages, venv, make_stage, first):
        callback = curriculum_module.curriculum_callback(stages, venv, make_stage, first)
        switch = callback._switch_if_due

        def logged() -> None:
            switch()
            log.model = callback.model
            log.append((callback.model.num_timesteps, venv.unwrapped.vector_env.config["duration"]))
            log.statistics.append(callback.model.get_vec_normalize_env())

        callback._switch_if_due = logged
        return callback

    monkeypatch.setattr(train, "curriculum_callback", spying)
    return log


def train_args(conf: str, tmp_path: Path, timesteps: int, eval_freq: int = 128) -> list[str]:
    flags = ["-c", conf, "-f", str(tmp_path / "logs"), "-n", str(timesteps), "--eval-freq", str(eval_freq)]
    return flags + ["--eval-episodes", "2", "--score-episodes", "0", "--env-kwargs", "duration:0.1", "--no-progress"]


def test_train_switches_stages_at_their_timesteps_and_resumes_in_the_stage_it_stopped_in(
    tmp_path, stage_log, monkeypatch
):
    built = []
    stage_env = train.stage_env
    monkeypatch.setattr(train, "stage_env", lambda run, k: (built.append(k), stage_env(run, k))[1])
    conf = conf_file(tmp_path / "conf.yml", {**TINY_PPO, "curriculum": STAGES})
    assert train.main(train_args(conf, tmp_path, 384)) == 0
    # The training start's check, then one per rollout: 0, 128 in stage 0, 256 in stage 1.
    assert stage_log == [(0, 0.3), (0, 0.3), (128, 0.3), (256, 0.2)]
    # Before training, stage 1 and the run's own task were built and reset (stage 0 is the training env); then
    # stage 1 at its change.
    assert built == [1, 2, 1]
    # One VecNormalize throughout: its statistics carry over the change and keep counting.
    statistics = stage_log.statistics
    assert all(s is statistics[0] for s in statistics) and statistics[0].obs_rms.count > 384
    run = tmp_path / "logs" / "ppo" / "chassis_Traction-v0_1"
    config = yaml.safe_load((run / "config.yml").read_text())
    assert config["env_kwargs"] == {"duration": 0.1}  # evaluations and the scoreboard: the run's own task
    assert config["hyperparams"]["curriculum"] == STAGES
    stage_log.clear()
    assert train.main(["--resume", str(run), "-n", "768", "--no-progress", "--score-episodes", "0"]) == 0
    # Built on the run's own task, switched back to stage 1 at the training start, on from 512 timesteps.
    assert stage_log == [(384, 0.2), (384, 0.2), (512, 0.1), (640, 0.1)]


def test_an_off_policy_agent_stores_the_new_stages_raw_observations(tmp_path, stage_log):
    """SAC stores the unnormalised observation: at a stage change it must be the new env's reset, on the stage's
    seeds (seed + stride·stage + i), not the last observation of the env it replaced."""
    entry = {"n_envs": 2, "normalize": True, "buffer_size": 1000, "learning_starts": 1000, "train_freq": 1}
    conf = conf_file(
        tmp_path / "sac.yml", {**entry, "curriculum": [{"timesteps": 64, "env_kwargs": {"duration": 0.3}}]}
    )
    assert train.main(["--algo", "sac", "--seed", "7", *train_args(conf, tmp_path, 96, eval_freq=0)]) == 0
    assert stage_log[0] == (0, 0.3) and stage_log[-1] == (94, 0.1)
    first = 7 + STAGE_SEED_STRIDE  # stage 1: the run's own task
    expected, _ = gym.make_vec(ENV, num_envs=2, vectorization_mode="vector_entry_point", duration=0.1).reset(
        seed=[first, first + 1]
    )
    buffer = stage_log.model.replay_buffer
    assert np.allclose(buffer.observations[32], expected)  # 64 timesteps of 2 envs: the switch's transition is the 33rd
    assert not np.allclose(buffer.observations[31], expected)
    # The episodes the change cut end at their last stored transition: n-step returns stop there, bootstrapped.
    assert buffer.timeouts[31].all() and not buffer.timeouts[30].any() and not buffer.dones[31].any()


def test_a_curriculum_longer_than_the_run_is_noted_and_too_many_envs_are_refused(tmp_path, capsys):
    run = {"env": ENV, "env_kwargs": {}, "hyperparams": {"curriculum": STAGES}, "seed": 0, "n_envs": 2}
    spaces = train.check_env_kwargs(ENV, {})
    train.check_curriculum({**run, "n_timesteps": 512}, spaces)
    assert "note: the curriculum's stages take 512 timesteps of the run's 512" in capsys.readouterr().out
    train.check_curriculum({**run, "n_timesteps": 513}, spaces)
    assert capsys.readouterr().out == ""
    with pytest.raises(train.CliError, match="at most that many --n-envs"):
        train.check_curriculum({**run, "n_timesteps": 513, "n_envs": STAGE_SEED_STRIDE + 1}, spaces)


@pytest.mark.parametrize(
    "env_id, stage, message",
    [
        (ENV, {"duration": -1.0}, "curriculum stage 0: invalid env kwargs for chassis/Traction-v0"),
        (
            ENV,
            {"action_mode": "slip_target"},
            "curriculum stage 0: action_mode='slip_target' (the run's 'torque') would",
        ),
        (ENV, {"scenario": "tab15"}, "vehicle="),
        ("chassis/MinimumTime-v0", {"braking_limit_feature": True}, "braking_limit_feature=True (the run's False)"),
    ],
)
def test_a_stage_that_fails_the_env_or_changes_its_spaces_is_one_line_before_any_work(
    tmp_path, capsys, env_id, stage, message
):
    conf = conf_file(
        tmp_path / "conf.yml", {**TINY_PPO, "curriculum": [{"timesteps": 64, "env_kwargs": stage}]}, env_id
    )
    out = tmp_path / "logs"
    assert train.main(["--env", env_id, "-c", conf, "-f", str(out), "-n", "128", "--no-progress"]) == 2
    errors = capsys.readouterr().err.strip().splitlines()
    assert len(errors) == 1 and message in errors[0], errors
    assert not out.exists()


def test_the_readmes_curriculum_example_passes_train_pys_checks():
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    block = readme.split("A curriculum: `curriculum:`", 1)[1].split("```yaml\n", 1)[1].split("```", 1)[0]
    [(env_id, entry)] = yaml.safe_load(block).items()
    run = {"env": env_id, "env_kwargs": entry["env_kwargs"], "hyperparams": entry, "seed": 0, "n_envs": 4}
    train.check_curriculum({**run, "n_timesteps": 10**7}, train.check_env_kwargs(env_id, entry["env_kwargs"]))
    assert len(train.curriculum(run)) == 2
