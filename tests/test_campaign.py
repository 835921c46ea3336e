"""Campaign machinery without the smoke suite's fixture: a campaign killed mid-training resumes its trial
from the checkpoint and ends with the timesteps of an uninterrupted run; trial names, failures, stale scores,
agent variants and changed config blocks; the search space and `leaderboard.py tune`."""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.campaign import Trial, read_record, trials_of
from agents.suite import load_suite

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "configs" / "leaderboard-smoke.yml"


def test_a_killed_campaign_resumes_its_trial_from_the_checkpoint(tmp_path):
    suite = tmp_path / "kill.yml"
    data = yaml.safe_load(SMOKE.read_text())
    entry = data["envs"]["chassis/Traction-v0"]
    entry.update(
        seeds=[0], timesteps=16384, checkpoint_freq=1024, eval_freq=100000, test_sets={"default": {"episodes": 2}}
    )
    suite.write_text(yaml.safe_dump({"name": "kill", "envs": {"chassis/Traction-v0": entry}}))
    out = tmp_path / "out"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    command = [sys.executable, str(ROOT / "leaderboard.py"), "run", "--suite", str(suite), "--out", str(out)]
    process = subprocess.Popen(
        command, cwd=ROOT, env=env, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    trial = trials_of(load_suite(suite))[0]
    checkpoint = trial.run_dir(out) / "model.zip"
    deadline = time.time() + 300
    while not checkpoint.is_file() and time.time() < deadline and process.poll() is None:
        time.sleep(0.2)
    assert checkpoint.is_file(), "no checkpoint was written"
    os.killpg(process.pid, signal.SIGKILL)  # the driver, the embedded Ray and its workers: no clean-up
    process.wait()
    assert read_record(trial.record_path(out)) is None  # the trial never finished
    resumed = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    record = read_record(trial.record_path(out))
    config = yaml.safe_load((trial.run_dir(out) / "config.yml").read_text())
    assert record["status"] == "finished" and config.get("resumed") == 1
    assert record["timesteps"] == 16384  # what the uninterrupted run ends with (16 collections of 1024)
    assert json.loads(next((out / "scores").rglob("ppo__seed0.json")).read_text())["training_seed"] == 0


def test_trial_names_and_folders_are_stable():
    trial = Trial("chassis/Traction-v0", "residual:src", 3, 100, None, {}, -1, 10, 10)
    assert trial.name == "chassis_Traction-v0__residual-src__seed3"
    assert trial.run_dir(Path("o")) == Path("o/runs/chassis_Traction-v0/residual-src/seed_3/ppo/chassis_Traction-v0_1")


def test_the_search_space_maps_to_rl_zoo_entries():
    from agents.search import entry_with, space

    base = {"n_envs": 64, "policy": "MlpPolicy", "policy_kwargs": "dict(net_arch=[64, 64])", "learning_rate": 3e-4}
    entry = entry_with(base, {"learning_rate": 1e-4, "net_arch": "[128, 128]", "log_std_init": -0.5, "n_steps": 256})
    assert entry["learning_rate"] == 1e-4 and entry["n_steps"] == 256 and entry["n_envs"] == 64
    assert entry["policy_kwargs"] == "dict(net_arch=[128, 128], log_std_init=-0.500)"
    assert base["learning_rate"] == 3e-4  # the base entry is not changed
    assert {"n_steps", "clip_range", "gae_lambda"} <= set(space("ppo")) and "tau" in space("sac")


def test_the_search_can_keep_the_base_blocks_discount():
    """A 500 Hz block's γ 0.999 is outside the searched discounts: the space adds it; others are unchanged."""
    from agents.sb3 import load_hyperparams
    from agents.search import GAMMAS, space

    base = load_hyperparams("ppo", "chassis/MinimumTime-v0", str(ROOT / "configs/experimental/ppo-shaped.yml"))
    assert base["gamma"] == 0.999
    assert space("ppo", base["gamma"])["gamma"].categories == [*GAMMAS, 0.999]
    assert space("sac", 0.99)["gamma"].categories == list(GAMMAS) == space("ppo")["gamma"].categories


def test_tune_samples_from_the_space_of_its_base_block(tmp_path, monkeypatch):
    """search() hands Tune the space with the -c block's γ (0.999) among the discounts (Ray is not started)."""

    from ray import tune

    import agents.campaign
    from agents.sb3 import load_hyperparams
    from agents.search import search

    class Handed(Exception):
        pass

    def tuner(trainable, param_space, **options):
        raise Handed(param_space, options)

    monkeypatch.setattr(agents.campaign, "init_ray", lambda address: None)
    monkeypatch.setattr(tune, "Tuner", tuner)
    conf = str(ROOT / "configs/experimental/ppo-shaped.yml")
    args = argparse.Namespace(env="chassis/MinimumTime-v0", algo="ppo", conf_file=conf, timesteps=1, time_budget=None)
    args.__dict__.update(eval_episodes=1, seed=0, trials=1, address=None, progress=False, startup_trials=4)
    with pytest.raises(Handed) as handed:
        search(args, load_hyperparams("ppo", args.env, conf), tmp_path / "best.yml")
    space, options = handed.value.args
    sampler = options["tune_config"].search_alg._sampler
    assert sampler._n_startup_trials == 4  # TPE models the scores from the fifth sample on
    assert 0.999 in space["sample"]["gamma"].categories and space["setup"]["conf_file"] == conf


def test_the_search_record_names_every_flag_that_shapes_the_samples_and_ranks_failures_last():
    from agents.search import ranked_scores, search_command

    args = argparse.Namespace(env="chassis/StickSlip-v0", algo="sac", conf_file=None, trials=8, timesteps=4_000_000)
    args.__dict__.update(time_budget=300.0, eval_episodes=32, seed=3, startup_trials=10)
    assert search_command(args) == (
        "leaderboard.py tune --env chassis/StickSlip-v0 --algo sac --trials 8 --timesteps 4000000 --time-budget 300"
        " --eval-episodes 32 --seed 3"
    )
    args.startup_trials = 4
    assert search_command(args).endswith("--seed 3 --startup-trials 4")
    ranked = ranked_scores([0.2, float("-inf"), -0.5, float("nan"), 0.7])
    assert ranked[:3] == [0.7, 0.2, -0.5] and not np.isfinite(ranked[3:]).any()


def test_tune_writes_the_best_sample_as_a_config_block(tmp_path):
    """The samples override the entry of the file given with -c (here the slip-target block, whose env_kwargs the
    written block keeps)."""
    out = tmp_path / "best.yml"
    command = [sys.executable, str(ROOT / "leaderboard.py"), "tune", "--env", "chassis/Traction-v0", "--trials", "2"]
    command += ["-c", "configs/ppo-slip-target.yml", "--timesteps", "1024", "--eval-episodes", "4"]
    command += ["--out", str(out), "--no-progress"]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    result = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    text = out.read_text()
    assert text.startswith(
        "# leaderboard.py tune --env chassis/Traction-v0 --algo ppo -c configs/ppo-slip-target.yml --trials 2"
        " --timesteps 1024 --eval-episodes 4 --seed 0\n"
    )
    block = yaml.safe_load(text)["chassis/Traction-v0"]
    assert block["policy_kwargs"].startswith("dict(net_arch=") and 1e-5 <= block["learning_rate"] <= 3e-3
    assert block["env_kwargs"] == {"action_mode": "slip_target"}
    from agents.sb3 import load_hyperparams

    assert load_hyperparams("ppo", "chassis/Traction-v0", out)["n_steps"] == block["n_steps"]  # train.py -c reads it


def test_tune_refuses_an_env_without_an_entry_before_any_sample(tmp_path, capsys):
    import leaderboard

    out = tmp_path / "tune" / "best.yml"
    assert leaderboard.main(["tune", "--env", "chassis/MinimumTime-v0", "--trials", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "no entry for 'chassis/MinimumTime-v0'" in err and "configs/experimental/ppo.yml" in err
    assert err.count("\n") == 1 and not (tmp_path / "tune").exists()
    assert (
        leaderboard.main(["tune", "--env", "chassis/Traction-v0", "--trials", "1", "-c", str(tmp_path / "no.yml")]) == 2
    )
    assert "does not exist" in capsys.readouterr().err
    hiding = tmp_path / "hiding.yml"
    hiding.write_text(yaml.safe_dump({"chassis/Traction-v0": {"hidden_observations": ["no_such_block"]}}))
    assert (
        leaderboard.main(
            ["tune", "--env", "chassis/Traction-v0", "--trials", "1", "-c", str(hiding), "--out", str(out)]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert "no_such_block" in err and err.count("\n") == 1 and not (tmp_path / "tune").exists()
    command = ["tune", "--env", "chassis/Traction-v0", "--trials", "4", "--startup-trials", "0", "--out", str(out)]
    assert leaderboard.main(command) == 2
    err = capsys.readouterr().err
    assert "--startup-trials must be >= 1" in err and err.count("\n") == 1 and not (tmp_path / "tune").exists()


def test_a_failing_trial_is_recorded_with_its_error_and_the_report_marks_it(tmp_path):
    from agents.campaign import run_trial
    from agents.report import trial_table

    suite = load_suite(SMOKE).only(["chassis/Traction-v0"])
    good = trials_of(suite)[0]
    bad = Trial(**{**good.spec(), "env_kwargs": {"surface": "lava"}})  # a suite would refuse it; a trial can fail
    record = run_trial(bad, tmp_path)
    assert record["status"] == "failed" and "unknown surface 'lava'" in record["error"]
    assert read_record(bad.record_path(tmp_path))["status"] == "failed"
    good_record = good.record_path(tmp_path)
    good_record.parent.mkdir(parents=True, exist_ok=True)
    good_record.write_text(bad.record_path(tmp_path).read_text())  # the report reads the suite's trial names
    rows = "\n".join(trial_table(suite, tmp_path))
    assert "**failed**: " in rows and "lava" in rows and "not run or interrupted" in rows  # seed 1 never ran


def test_a_score_from_older_env_baseline_or_agent_feeding_code_is_stale(tmp_path, monkeypatch):
    from agents import campaign
    from agents.suite import TestSet

    (tmp_path / "envs").mkdir()
    law = tmp_path / "envs" / "law.py"
    law.write_text("GAIN = 1.0\n")
    before = campaign.code_digest(tmp_path, ("envs",))
    law.write_text("GAIN = 2.0\n")
    campaign.code_digest.cache_clear()
    assert campaign.code_digest(tmp_path, ("envs",)) != before
    feeding = tmp_path / "agents" / "sb3.py"  # how an agent is fed its observation decides its score too
    feeding.parent.mkdir()
    feeding.write_text("HELD = 1e-3\n")
    before = campaign.code_digest(tmp_path, ("envs", "agents/sb3.py"))
    feeding.write_text("HELD = 1e-2\n")
    campaign.code_digest.cache_clear()
    assert campaign.code_digest(tmp_path, ("envs", "agents/sb3.py")) != before
    assert {"agents/sb3.py", "agents/residual.py", "evaluate.py"} <= set(campaign.SCORED_CODE)
    item = campaign.Scoring("chassis/Traction-v0", TestSet("default", 4, 1000, {}), "src")
    fingerprint = item.fingerprint(tmp_path)
    monkeypatch.setattr(campaign, "code_digest", lambda: "another")
    assert item.fingerprint(tmp_path) != fingerprint


def test_a_trial_whose_config_block_changed_is_not_finished_and_trains_again(tmp_path):
    from agents.campaign import current_hyperparams, is_finished, write_yaml

    conf = tmp_path / "ppo.yml"
    conf.write_text((ROOT / "configs" / "ppo.yml").read_text())
    trial = Trial("chassis/Traction-v0", "ppo", 0, 1024, None, {"duration": 0.5}, 8, 10, 10, conf_file=str(conf))
    out = tmp_path / "out"
    hyperparams, env_kwargs = current_hyperparams(trial)
    write_yaml(trial.run_dir(out) / "config.yml", {"hyperparams": hyperparams, "env_kwargs": env_kwargs})
    write_yaml(trial.record_path(out), {"status": "finished", "spec": trial.spec()})
    assert is_finished(trial, out)
    conf.write_text(conf.read_text().replace("n_steps: 128", "n_steps: 256"))
    assert not is_finished(trial, out)  # the agent was trained with n_steps 128: it is trained again


def test_a_finished_trial_whose_budget_changed_trains_afresh(tmp_path, monkeypatch):
    """A finished run is not continued under a new budget (that would train another agent than a fresh run); an
    interrupted one (no finished record) resumes from its checkpoint."""
    import dataclasses

    import train
    from agents.campaign import current_hyperparams, run_trial, write_yaml

    trial = Trial("chassis/Traction-v0", "ppo", 0, 2048, None, {"duration": 0.5}, 8, 10, 10)
    out = tmp_path / "out"
    argvs = []
    monkeypatch.setattr(train, "main", lambda argv: argvs.append(argv) or 0)
    hyperparams, env_kwargs = current_hyperparams(trial)

    def checkpointed_run(record_spec):
        write_yaml(trial.run_dir(out) / "config.yml", {"hyperparams": hyperparams, "env_kwargs": env_kwargs})
        (trial.run_dir(out) / "model.zip").write_bytes(b"checkpoint")
        if record_spec is not None:
            write_yaml(trial.record_path(out), {"status": "finished", "spec": record_spec})

    checkpointed_run(dataclasses.replace(trial, timesteps=1024).spec())  # finished at 1024 timesteps
    run_trial(trial, out)
    assert "--resume" not in argvs[-1] and not trial.run_dir(out).exists()
    trial.record_path(out).unlink()
    checkpointed_run(None)  # interrupted
    run_trial(trial, out)
    assert argvs[-1][:2] == ["--resume", str(trial.run_dir(out))]
