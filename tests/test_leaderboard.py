"""leaderboard.py: bad suites refused before any trial; the smoke suite end to end on an embedded Ray
(outputs exist and parse, the aggregate is computed); a rerun skips everything; an agent variant's trial.
The campaign's other machinery (resume after a kill, failures, staleness, tune) is tests/test_campaign.py."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import leaderboard
from agents.campaign import read_record, train_argv, trials_of
from agents.suite import SuiteError, load_suite, parse_suite

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "configs" / "leaderboard-smoke.yml"
GOOD = {
    "name": "t",
    "envs": {
        "chassis/Traction-v0": {
            "algos": ["ppo"],
            "seeds": [0],
            "timesteps": 1024,
            "test_sets": {"default": {"episodes": 4, "seed": 1000}},
        }
    },
}


def _with(path: list[str], value) -> dict:
    data = yaml.safe_load(yaml.safe_dump(GOOD))
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


@pytest.mark.parametrize(
    "data, message",
    [
        ({"name": "t", "envs": {"chassis/Nope-v0": GOOD["envs"]["chassis/Traction-v0"]}}, "unknown env"),
        (_with(["envs", "chassis/Traction-v0", "algos"], ["ppo", "dqn"]), "unknown algo 'dqn'"),
        (_with(["envs", "chassis/Traction-v0", "algos"], ["residual:nope"]), "no baseline 'nope'"),
        (_with(["envs", "chassis/Traction-v0", "baselines"], ["src", "nope"]), "unknown baselines ['nope']"),
        (_with(["envs", "chassis/Traction-v0", "seeds"], [0, -1]), "seeds must be"),
        (_with(["envs", "chassis/Traction-v0", "timesteps"], -5), "timesteps must be"),
        (_with(["envs", "chassis/Traction-v0", "env_kwargs"], {"surface": "lava"}), "unknown surface"),
        (_with(["envs", "chassis/Traction-v0", "test_sets"], {"default": {"episodes": 0}}), "episodes must be"),
        (_with(["envs", "chassis/Traction-v0", "colour"], "red"), "unknown keys ['colour']"),
        ({"envs": {}}, "name must be"),
        (_with(["envs", "chassis/Traction-v0", "agents"], {"a b": {"algo": "ppo"}}), "a label is letters"),
        (
            _with(["envs", "chassis/Traction-v0", "agents"], {"src": {"algo": "ppo"}}),
            "already an algo's or a baseline's",
        ),
        (_with(["envs", "chassis/Traction-v0", "agents"], {"x": {"env_kwargs": {}}}), "give its algo"),
        (_with(["envs", "chassis/Traction-v0", "agents"], {"x": {"algo": "dqn"}}), "unknown algo 'dqn'"),
        (_with(["envs", "chassis/Traction-v0", "agents"], {"x": {"algo": "ppo", "lr": 1}}), "unknown keys ['lr']"),
        (_with(["envs", "chassis/Traction-v0", "agents"], {"x": {"algo": "ppo", "conf_file": "no.yml"}}), "not a file"),
        (
            _with(["envs", "chassis/Traction-v0", "agents"], {"x": {"algo": "ppo", "env_kwargs": {"surface": "lava"}}}),
            "unknown surface",
        ),
        (
            _with(["envs", "chassis/Traction-v0", "agents"], {"x": {"algo": "ppo", "time_budget": 0}}),
            "time_budget must",
        ),
        (_with(["envs", "chassis/Traction-v0", "agents"], {"x": {"algo": "ppo", "timesteps": 1.5}}), "timesteps must"),
    ],
)
def test_a_bad_suite_is_one_line_naming_the_problem(data, message):
    with pytest.raises(SuiteError, match=message.replace("[", r"\[").replace("]", r"\]")) as err:
        parse_suite(data, "suite.yml")
    assert "\n" not in str(err.value) and str(err.value).startswith("suite.yml")


def test_a_suite_agent_hiding_a_block_its_env_lacks_is_refused(tmp_path):
    conf = tmp_path / "conf.yml"
    conf.write_text(yaml.safe_dump({"chassis/Traction-v0": {"hidden_observations": ["speed", "no_such_block"]}}))
    data = _with(["envs", "chassis/Traction-v0", "agents"], {"x": {"algo": "ppo", "conf_file": str(conf)}})
    with pytest.raises(SuiteError, match=r"'ppo'.*\['no_such_block'\] are not observation blocks") as err:
        parse_suite(data, "suite.yml")
    assert "\n" not in str(err.value)


def test_the_cli_refuses_a_bad_or_malformed_suite_with_exit_2_before_any_trial(tmp_path, capsys):
    malformed = tmp_path / "bad.yml"
    malformed.write_text("name: x\nenvs: [unclosed\n")
    negative = tmp_path / "neg.yml"
    negative.write_text(yaml.safe_dump(_with(["envs", "chassis/Traction-v0", "seeds"], [-3])))
    for suite, message in (
        (malformed, "malformed YAML at line"),
        (negative, "seeds must be"),
        (tmp_path / "no.yml", "cannot read"),
    ):
        out = tmp_path / "out"
        assert leaderboard.main(["run", "--suite", str(suite), "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.startswith("leaderboard.py: error:") and message in err and err.count("\n") == 1
        assert not out.exists()  # nothing written, no trial started
    assert leaderboard.main(["run", "--suite", str(SMOKE), "--only", "chassis/Cornering-v0"]) == 2
    assert "not in suite" in capsys.readouterr().err
    assert leaderboard.main(["report", "--out", str(tmp_path)]) == 2
    assert "no suite.yml" in capsys.readouterr().err


def test_the_committed_suites_are_valid_and_cover_every_env():
    import envs

    full = load_suite(ROOT / "configs" / "leaderboard.yml")
    assert {plan.env_id for plan in full.envs} == set(envs.ENVIRONMENTS)
    for plan in full.envs:
        assert {"default", "test"} <= {t.name for t in plan.test_sets} and len(plan.seeds) >= 3
    assert load_suite(SMOKE).name == "smoke"


def _campaign(out: Path, *extra: str) -> subprocess.CompletedProcess:
    """The smoke suite with --out relative to the working directory (Tune runs trials in their own)."""
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    command = [sys.executable, str(ROOT / "leaderboard.py"), "run", "--suite", str(SMOKE), "--out", out.name, *extra]
    return subprocess.run(command, cwd=out.parent, env=env, capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("smoke")
    first = _campaign(out)
    assert first.returncode == 0, first.stderr[-3000:]
    return out, first


def test_the_smoke_suite_runs_end_to_end(smoke):
    out, _ = smoke
    suite = load_suite(SMOKE)
    for trial in trials_of(suite):
        record = read_record(trial.record_path(out))
        assert record["status"] == "finished" and record["timesteps"] == record["timesteps_planned"]
    rows = list(csv.DictReader((out / "scores.csv").open()))
    assert {"env_id", "test_set", "controller", "training_seed", "episode", "seed", "score"} <= set(rows[0])
    traction = [r for r in rows if r["env_id"] == "chassis/Traction-v0" and r["test_set"] == "test"]
    assert {r["controller"] for r in traction} == {"full_throttle", "src", "ppo", "ppo_smooth"}
    assert {r["training_seed"] for r in traction if r["controller"] == "ppo"} == {"0", "1"}
    assert all(float(r["score"]) == 0.0 for r in traction if r["controller"] == "full_throttle")  # the reference
    aggregate = list(csv.DictReader((out / "aggregate.csv").open()))
    ppo = next(r for r in aggregate if r["controller"] == "ppo" and r["test_set"] == "default")
    assert float(ppo["mean_low"]) <= float(ppo["mean"]) <= float(ppo["mean_high"])
    assert 0.0 <= float(ppo["p_improve_src"]) <= 1.0 and ppo["runs"] == "2"
    text = (out / "leaderboard.md").read_text()
    assert (
        "## chassis/Traction-v0 — `test`" in text and "physical limit" in text and "Learned agents across envs" in text
    )
    assert any(p.suffix == ".png" for p in (out / "plots").iterdir())


def test_a_rerun_skips_every_finished_trial_and_scoring(smoke):
    out, _ = smoke
    stamps = {p: p.stat().st_mtime_ns for p in (out / "scores").rglob("*.json")}
    records = {p: p.read_text() for p in (out / "trials").glob("*.yml")}
    again = _campaign(out)
    assert again.returncode == 0, again.stderr[-3000:]
    n = len(trials_of(load_suite(SMOKE)))
    assert f"{n} trials, {n} finished before" in again.stdout and "up to date" in again.stdout
    assert {p: p.stat().st_mtime_ns for p in (out / "scores").rglob("*.json")} == stamps
    assert {p: p.read_text() for p in (out / "trials").glob("*.yml")} == records


def test_an_agent_variant_trains_with_its_own_keywords_and_is_scored_under_its_label(tmp_path):
    conf = tmp_path / "ppo.yml"
    conf.write_text((ROOT / "configs" / "ppo.yml").read_text())
    data = _with(["envs", "chassis/Traction-v0", "env_kwargs"], {"duration": 0.5})
    data["envs"]["chassis/Traction-v0"]["agents"] = {
        "ppo_smooth": {"algo": "ppo", "env_kwargs": {"action_rate_weight": 0.1}, "conf_file": str(conf)}
    }
    plain, variant = trials_of(parse_suite(data))
    assert (plain.controller, variant.controller) == ("ppo", "ppo_smooth") and variant.algo == "ppo"
    assert variant.env_kwargs == {"duration": 0.5, "action_rate_weight": 0.1}
    assert "label" not in plain.spec() and variant.spec()["label"] == "ppo_smooth"  # old records still match
    out = tmp_path / "out"
    argv = train_argv(variant, out)
    assert argv[argv.index("--conf-file") + 1] == str(conf.resolve())
    assert "action_rate_weight:0.1" in argv and "duration:0.5" in argv and "--conf-file" not in train_argv(plain, out)
    assert variant.log_folder(out) != plain.log_folder(out) and "ppo_smooth" in variant.name


def test_an_agent_variant_may_have_its_own_budget():
    """A variant's timesteps and time_budget replace the env's for its runs only; a key it leaves out is the env's."""
    data = _with(["envs", "chassis/Traction-v0", "time_budget"], 60)
    data["envs"]["chassis/Traction-v0"]["agents"] = {
        "slow": {"algo": "ppo", "time_budget": 120},
        "long": {"algo": "ppo", "timesteps": 2048},
    }
    plain, slow, long = trials_of(parse_suite(data))
    assert (plain.timesteps, plain.time_budget) == (1024, 60.0)
    assert (slow.timesteps, slow.time_budget) == (1024, 120.0) and (long.timesteps, long.time_budget) == (2048, 60.0)
    for trial, budget, timesteps in ((slow, "120.0", "1024"), (long, "60.0", "2048")):
        argv = train_argv(trial, Path("out"))
        assert argv[argv.index("--time-budget") + 1] == budget and argv[argv.index("-n") + 1] == timesteps
