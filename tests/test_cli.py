"""train.py and evaluate.py end to end on tiny budgets, and their error handling."""

import contextlib
import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import evaluate
import train

ROOT = Path(__file__).resolve().parent.parent
TINY = ["--env-kwargs", "duration:0.1"]


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=300)


@contextlib.contextmanager
def umask(mask: int):
    """Run with this umask: the modes a run's files get are then known (0o644 under 0o022)."""
    previous = os.umask(mask)
    try:
        yield
    finally:
        os.umask(previous)


def modes_of_files(folder: Path) -> dict[str, int]:
    return {str(p.relative_to(folder)): p.stat().st_mode & 0o777 for p in folder.rglob("*") if p.is_file()}


@pytest.fixture(scope="module")
def trained_run(tmp_path_factory):
    logs = tmp_path_factory.mktemp("logs")
    with umask(0o022):
        budget = ["-n", "1024", "--n-envs", "8", "--eval-freq", "512", "--eval-episodes", "2", "--score-episodes", "2"]
        code = train.main([*budget, "-f", str(logs), *TINY])
    assert code == 0
    return logs / "ppo" / "chassis_Traction-v0_1"


def test_train_writes_every_file_readable_by_others(trained_run):
    """Like an ordinary open(): 0o666 less the umask, not mkstemp's 0o600."""
    modes = modes_of_files(trained_run)
    written = {"model.zip", "vecnormalize.pkl", "best_model.zip", "config.yml", "best.yml", "scoreboard/scoreboard.md"}
    assert written <= set(modes)
    assert modes == dict.fromkeys(modes, 0o644)


def test_train_writes_a_complete_run_folder(trained_run):
    for name in (
        "config.yml",
        "model.zip",
        "vecnormalize.pkl",
        "best_model.zip",
        "best_vecnormalize.pkl",
        "scoreboard/scoreboard.csv",
    ):
        assert (trained_run / name).is_file(), name
    config = yaml.safe_load((trained_run / "config.yml").read_text())
    assert config["algo"] == "ppo" and config["n_envs"] == 8 and config["env_kwargs"] == {"duration": 0.1}
    assert config["hyperparams"]["n_steps"] == 128  # from configs/ppo.yml
    assert not list(trained_run.glob(".*")), "temporary files left behind"


def test_train_resume_continues_the_run(trained_run):
    from agents.sb3 import load_agent

    before = yaml.safe_load((trained_run / "best.yml").read_text())
    start = load_agent("ppo", trained_run / "model.zip").model.num_timesteps
    assert (
        train.main(
            [
                "--resume",
                str(trained_run),
                "-n",
                "3072",
                "--eval-freq",
                "512",
                "--eval-episodes",
                "2",
                "--score-episodes",
                "0",
            ]
        )
        == 0
    )
    assert load_agent("ppo", trained_run / "model.zip").model.num_timesteps >= 3072 > start
    config = yaml.safe_load((trained_run / "config.yml").read_text())
    assert config["n_timesteps"] == 3072 and config["resumed"] == 1  # a later --resume knows the new budget
    after = yaml.safe_load((trained_run / "best.yml").read_text())
    assert after["mean_return"] >= before["mean_return"]  # the best model is only replaced by a better one
    assert after["timesteps"] == before["timesteps"] or after["timesteps"] > start


def test_evaluate_end_to_end_csv_schema(trained_run, tmp_path):
    out = tmp_path / "scores"
    with umask(0o022):
        controllers = ["--controllers", "src,full_throttle", "--agent", f"ppo={trained_run}"]
        code = evaluate.main([*controllers, "--episodes", "3", "--seed", "7", "--out", str(out), *TINY])
    assert code == 0
    modes = modes_of_files(out)
    assert modes == dict.fromkeys(modes, 0o644) and "scoreboard.csv" in modes
    with open(out / "scoreboard.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 9
    from envs.traction import METRICS

    assert list(rows[0])[:5] == ["env_id", "scenario", "controller", "episode", "seed"]
    assert set(METRICS) <= set(rows[0])
    assert {r["controller"] for r in rows} == {"src", "full_throttle", "ppo"}
    assert [r["seed"] for r in rows[:3]] == ["7", "8", "9"]
    assert "physical limit" in (out / "scoreboard.md").read_text()
    assert (out / "summary.png").is_file() and (out / "src_episode0.png").is_file()


@pytest.mark.parametrize(
    "args, message",
    [
        (["evaluate.py", "--controllers", "src,warp_drive"], "unknown controller 'warp_drive'"),
        (["evaluate.py", "--agent", "ppo=/nonexistent/model.zip"], "does not exist"),
        (["evaluate.py", "--env-kwargs", "surface:'lava'"], "surface"),
        (["evaluate.py", "--env-kwargs", "surface:snow"], "not a Python literal"),
        (["evaluate.py", "--env", "chassis/Nope-v0"], "unknown env id"),
        (["train.py", "--env-kwargs", "duration:-1.0"], "duration"),
        (["train.py", "--conf-file", "MALFORMED"], "not valid YAML"),
        (["train.py", "--resume", "/nonexistent/run"], "no config.yml"),
        (["train.py", "--conf-file", "BADVALUE", "-n", "64"], "hyperparameters are invalid"),
        (["evaluate.py", "--out", "FILE"], "is not a folder"),
        (["evaluate.py", "--env-kwargs", "vehicle_params:{'mass':0}"], "mass"),
    ],
)
def test_cli_errors_are_one_line_and_write_nothing(tmp_path, args, message):
    bad = tmp_path / "bad.yml"
    if "MALFORMED" in args:
        bad.write_text("chassis/Traction-v0:\n  n_envs: [1,\n")
    if "BADVALUE" in args:
        bad.write_text("chassis/Traction-v0:\n  n_envs: 2\n  policy: MlpPolicy\n  batch_size: -5\n")
    args = [str(bad) if a in ("MALFORMED", "BADVALUE") else a for a in args]
    out = tmp_path / "out"
    extra = ["--out", str(out)] if args[0] == "evaluate.py" else ["-f", str(out)]
    if "FILE" in args:
        out.write_text("not a folder")
        args, extra, out = [str(out) if a == "FILE" else a for a in args], [], tmp_path / "never"
    result = run_cli(*args, *extra)
    assert result.returncode != 0
    errors = result.stderr.strip().splitlines()
    assert len(errors) == 1 and ": error: " in errors[0] and message in errors[0], result.stderr
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert not out.exists()


@pytest.mark.parametrize("signal_name", ["SIGINT", "SIGTERM"])
def test_ctrl_c_or_sigterm_saves_a_checkpoint(tmp_path, signal_name):
    import signal
    import time

    logs = tmp_path / "logs"
    proc = subprocess.Popen(
        [sys.executable, "train.py", "-n", "10000000", "--n-envs", "8", "--eval-freq", "0", "-f", str(logs), *TINY],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # As a background job of a non-interactive shell: SIGINT ignored at start.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),
    )
    run = logs / "ppo" / "chassis_Traction-v0_1"
    deadline = time.time() + 120
    while not (run / "config.yml").exists() and time.time() < deadline:
        time.sleep(0.2)
    time.sleep(3.0)  # let it train a little
    proc.send_signal(getattr(signal, signal_name))
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "checkpoint saved" in out
    assert (run / "model.zip").is_file() and (run / "vecnormalize.pkl").is_file()
    import pickle

    from agents.sb3 import load_agent

    steps = load_agent("ppo", run / "model.zip").model.num_timesteps
    with open(run / "vecnormalize.pkl", "rb") as handle:
        stats = pickle.load(handle)
    assert stats.obs_rms.count == pytest.approx(1e-4 + 8 + steps)  # the reset's 8 rows, then one per timestep


def test_time_budget_stops_training_and_still_saves(tmp_path, capsys):
    logs = tmp_path / "logs"
    code = train.main(
        [
            "-n",
            "100000000",
            "--time-budget",
            "2",
            "--n-envs",
            "8",
            "--eval-freq",
            "0",
            "--score-episodes",
            "0",
            "-f",
            str(logs),
            *TINY,
        ]
    )
    assert code == 0
    run = logs / "ppo" / "chassis_Traction-v0_1"
    from agents.sb3 import load_agent

    steps = load_agent("ppo", run / "model.zip").model.num_timesteps
    assert 0 < steps < 100_000_000
    assert f"{steps} timesteps" in capsys.readouterr().out
    assert train.main(["--time-budget", "0", "-f", str(logs)]) == 2


def test_minimum_time_trains_and_scores_on_a_tiny_budget(tmp_path):
    """The second env through the same CLI: PPO, its run folder and its scoreboard (tab7)."""
    logs = tmp_path / "logs"
    code = train.main(
        [
            "--env",
            "chassis/MinimumTime-v0",
            "-c",
            str(ROOT / "configs" / "experimental" / "ppo.yml"),
            "-n",
            "512",
            "--n-envs",
            "4",
            "--eval-freq",
            "0",
            "--score-episodes",
            "1",
            "-f",
            str(logs),
            "--env-kwargs",
            "scenario:'tab7'",
        ]
    )
    assert code == 0
    board = (logs / "ppo" / "chassis_MinimumTime-v0_1" / "scoreboard" / "scoreboard.md").read_text()
    for name in ("bang_bang_estimated", "bang_bang_uniform", "bang_bang_true_map", "ppo", "physical limit"):
        assert name in board


def test_tire_workload_trains_and_scores_on_a_tiny_budget(tmp_path):
    """The third env through the same CLI: SAC on the cornering task with the brush tire."""
    logs = tmp_path / "logs"
    code = train.main(
        [
            "--algo",
            "sac",
            "--env",
            "chassis/TireWorkload-v0",
            "-n",
            "512",
            "--n-envs",
            "4",
            "--eval-freq",
            "0",
            "--score-episodes",
            "2",
            "-f",
            str(logs),
            "--env-kwargs",
            "scenario:'cornering'",
            "tire_model:'brush'",
        ]
    )
    assert code == 0
    board = (logs / "sac" / "chassis_TireWorkload-v0_1" / "scoreboard" / "scoreboard.md").read_text()
    for name in ("lambda_method", "fixed_slip", "optimal_pair (privileged oracle)", "sac", "physical limit"):
        assert name in board


def test_stick_slip_trains_and_scores_on_a_tiny_budget(tmp_path):
    """The fourth env through the same CLI: PPO on short step moves."""
    logs = tmp_path / "logs"
    code = train.main(
        [
            "--env",
            "chassis/StickSlip-v0",
            "-n",
            "1024",
            "--n-envs",
            "4",
            "--eval-freq",
            "0",
            "--score-episodes",
            "2",
            "-f",
            str(logs),
            "--env-kwargs",
            "scenario:'step'",
            "moves:1",
        ]
    )
    assert code == 0
    board = (logs / "ppo" / "chassis_StickSlip-v0_1" / "scoreboard" / "scoreboard.md").read_text()
    for name in ("adaptive", "adaptive_no_pe", "pid", "ppo", "estimate_mass"):
        assert name in board


def test_preview_suspension_trains_and_scores_on_a_tiny_budget(tmp_path):
    """The fifth env through the same CLI: SAC on short bumpy field runs with the sensing
    features; evaluate.py then scores it on an env with the features (the observation it
    was trained on) beside the baselines on the plain env, on the same episodes."""
    logs = tmp_path / "logs"
    code = train.main(
        [
            "--algo",
            "sac",
            "--env",
            "chassis/PreviewSuspension-v0",
            "-n",
            "512",
            "--n-envs",
            "4",
            "--eval-freq",
            "0",
            "--score-episodes",
            "2",
            "-f",
            str(logs),
            "--env-kwargs",
            "scenario:'field'",
            "duration:2.0",
            "sensing_features:True",
        ]
    )
    assert code == 0
    run = logs / "sac" / "chassis_PreviewSuspension-v0_1"
    board = (run / "scoreboard" / "scoreboard.md").read_text()
    for name in (
        "passive",
        "roughness",
        "bump_preview",
        "preview_semi_active",
        "skyhook",
        "sac",
        "improvement_body_accel_pct",
        "roughness_index",
    ):
        assert name in board
    out = tmp_path / "eval"
    args = [
        "--env",
        "chassis/PreviewSuspension-v0",
        "--controllers",
        "passive",
        "--agent",
        f"sac={run}",
        "--episodes",
        "2",
        "--out",
        str(out),
        "--no-plots",
        "--env-kwargs",
        "duration:2.0",
    ]
    assert evaluate.main(args) == 0
    scoreboard = (out / "scoreboard.md").read_text()
    assert "sac [sensing_features=True]" in scoreboard


def test_cornering_trains_a_residual_agent_and_scores_it(tmp_path):
    """The sixth env through the same CLI: a PPO correction over the λ-Method in the traction
    corner, scored beside both baselines and the friction-circle limit."""
    logs = tmp_path / "logs"
    code = train.main(
        [
            "--env",
            "chassis/Cornering-v0",
            "-n",
            "1024",
            "--n-envs",
            "4",
            "--eval-freq",
            "0",
            "--score-episodes",
            "2",
            "-f",
            str(logs),
            "--env-kwargs",
            "scenario:'traction'",
            "--residual",
            "lambda_method",
        ]
    )
    assert code == 0
    board = (logs / "ppo" / "chassis_Cornering-v0_1" / "scoreboard" / "scoreboard.md").read_text()
    for name in (
        "lambda_method",
        "conventional",
        "ppo_residual_lambda_method",
        "physical limit",
        "limit_ratio",
        "min_workload",
    ):
        assert name in board


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs a Linux /proc")
@pytest.mark.parametrize("flag", [("evaluate.py", "--out"), ("train.py", "-f")])
def test_an_output_folder_the_file_system_refuses_is_one_line_before_any_work(flag):
    """/proc passes os.access as root but refuses new entries: the probe write catches it."""
    script, option = flag
    proc = run_cli(script, option, "/proc/chassis-gym-out")
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "cannot write in /proc" in proc.stderr


@pytest.mark.parametrize("flag", ["-n", "--n-envs"])
@pytest.mark.parametrize("value", ["0", "-5", "2.5"])
def test_count_flags_refuse_values_that_would_silently_mean_the_config(flag, value):
    proc = run_cli("train.py", flag, value)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert flag in proc.stderr or "integer" in proc.stderr
