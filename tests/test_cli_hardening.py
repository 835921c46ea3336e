"""train.py and evaluate.py: every user error is one line on stderr with exit status 2, output
locations are checked before any work, nothing is lost or left half-written on an interrupt."""

from __future__ import annotations

import contextlib
import fcntl
import os
import pickle
import pty
import signal
import struct
import subprocess
import sys
import termios
from pathlib import Path
from typing import Any, Callable

import pytest
import tomllib
import yaml

import evaluate
import train

ROOT = Path(__file__).resolve().parent.parent
TINY = ["--env-kwargs", "duration:0.1"]
QUIET_TRAIN = ["--eval-freq", "0", "--score-episodes", "0"]


def run_cli(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def one_error_line(stderr: str, prog: str) -> str:
    """The only line of stderr, which must be `prog: error: …`."""
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith(f"{prog}: error: "), stderr
    return lines[0]


def exit_code(main: Callable[[list[str]], int], argv: list[str]) -> int:
    """main's return value, or the status it exited with."""
    try:
        return main(argv)
    except SystemExit as exit_:
        return int(exit_.code or 0)


def forbid(*names: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Make module attributes `module:attr` fail the test when called: work that must not start."""
    import importlib

    for name in names:
        module, attr = name.split(":")

        def called(*args: Any, _name: str = name, **kwargs: Any) -> None:
            raise AssertionError(f"{_name} ran although the command line was refused")

        monkeypatch.setattr(importlib.import_module(module), attr, called)


# 1. argparse errors -------------------------------------------------------------------------

PARSER_ERRORS = [
    (train, ["--bogus"], "unrecognized arguments: --bogus"),
    (train, ["--seed"], "expected one argument"),
    (train, ["--n-envs", "four"], "is not an integer"),
    (train, ["--algo", "dqn"], "invalid choice"),
    (train, ["--env-kwargs", "surface:snow"], "not a Python literal"),
    (evaluate, ["--bogus"], "unrecognized arguments: --bogus"),
    (evaluate, ["--episodes"], "expected one argument"),
    (evaluate, ["--episodes", "3.5"], "invalid int value"),
    (evaluate, ["--env-kwargs", "broken"], "expects key:value"),
]


@pytest.mark.parametrize("module, argv, message", PARSER_ERRORS)
def test_argparse_errors_are_one_line_exit_2(module, argv, message, capsys):
    assert exit_code(module.main, argv) == 2
    out, err = capsys.readouterr()
    assert message in one_error_line(err, f"{module.__name__}.py")
    assert out == ""


@pytest.mark.parametrize("script, argv", [("train.py", ["--algo", "dqn"]), ("evaluate.py", ["--seed"])])
def test_argparse_errors_are_one_line_from_the_shell(script, argv):
    result = run_cli(script, *argv)
    assert result.returncode == 2
    one_error_line(result.stderr, script)


@pytest.mark.parametrize("module", [train, evaluate])
def test_help_still_prints_the_full_usage(module, capsys):
    assert exit_code(module.main, ["--help"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: ") and "--no-progress" in out and "--seed" in out


@pytest.mark.parametrize(
    "module, flag",
    [(train, "--seed"), (train, "--score-seed"), (evaluate, "--seed")],
)
@pytest.mark.parametrize("value", ["-1", str(2**64), "1.5", "0x10"])
def test_seeds_are_non_negative_integers_below_2_to_the_64(module, flag, value, tmp_path, capsys, monkeypatch):
    forbid("agents.sb3:make_vec_env", "evaluate:run_scoreboard", monkeypatch=monkeypatch)
    out = ["--out", str(tmp_path / "out")] if module is evaluate else ["-f", str(tmp_path / "out")]
    assert exit_code(module.main, [flag, value, *out]) == 2
    assert flag in one_error_line(capsys.readouterr().err, f"{module.__name__}.py")


@pytest.mark.parametrize("module, flag", [(train, "seed"), (train, "score_seed"), (evaluate, "seed")])
def test_the_largest_seed_is_accepted(module, flag):
    args = module.build_parser().parse_args([f"--{flag.replace('_', '-')}", str(2**64 - 1)])
    assert getattr(args, flag) == 2**64 - 1


def test_seed_ranges_must_fit_the_episodes(tmp_path, capsys, monkeypatch):
    forbid("evaluate:run_scoreboard", monkeypatch=monkeypatch)
    argv = ["--seed", str(2**64 - 2), "--episodes", "3", "--controllers", "src", "--out", str(tmp_path / "out")]
    assert exit_code(evaluate.main, argv) == 2
    assert "--seed" in one_error_line(capsys.readouterr().err, "evaluate.py")


# 2. output locations -----------------------------------------------------------------------


@pytest.fixture
def notes(tmp_path: Path) -> Path:
    path = tmp_path / "notes.txt"
    path.write_text("a regular file\n")
    return path


def test_evaluate_out_below_a_file_fails_before_any_episode(notes, capsys, monkeypatch):
    forbid("evaluate:run_scoreboard", "agents.sb3:load_agent", monkeypatch=monkeypatch)
    argv = ["--controllers", "src", "--episodes", "1", "--out", str(notes / "sub" / "deeper"), *TINY]
    assert exit_code(evaluate.main, argv) == 2
    line = one_error_line(capsys.readouterr().err, "evaluate.py")
    assert "--out" in line and "notes.txt" in line and "not a folder" in line
    assert notes.read_text() == "a regular file\n"


def test_train_log_folder_below_a_file_fails_before_building_anything(notes, capsys, monkeypatch):
    forbid("agents.sb3:make_vec_env", "agents.sb3:build_model", monkeypatch=monkeypatch)
    assert exit_code(train.main, ["-n", "64", "-f", str(notes / "sub"), *TINY]) == 2
    line = one_error_line(capsys.readouterr().err, "train.py")
    assert "--log-folder" in line and "notes.txt" in line


def test_train_tensorboard_folder_below_a_file_fails_up_front(notes, tmp_path, capsys, monkeypatch):
    forbid("agents.sb3:make_vec_env", monkeypatch=monkeypatch)
    monkeypatch.setattr(train, "tensorboard_installed", lambda: True)
    argv = ["-n", "64", "-f", str(tmp_path / "logs"), "--tensorboard-log", str(notes / "tb"), *TINY]
    assert exit_code(train.main, argv) == 2
    assert "--tensorboard-log" in one_error_line(capsys.readouterr().err, "train.py")


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into a read-only folder")
def test_an_output_folder_without_write_permission_is_refused(tmp_path, capsys, monkeypatch):
    forbid("evaluate:run_scoreboard", monkeypatch=monkeypatch)
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    try:
        assert exit_code(evaluate.main, ["--controllers", "src", "--out", str(locked / "out")]) == 2
        assert "permission" in one_error_line(capsys.readouterr().err, "evaluate.py")
    finally:
        locked.chmod(0o700)


def test_check_output_folder_accepts_what_can_be_created(tmp_path):
    from agents.cli import check_output_folder

    check_output_folder(tmp_path / "a" / "b" / "c", "--out")  # nothing there yet: fine
    assert not (tmp_path / "a").exists()  # checking creates nothing


# 3. timesteps rounded up to whole rollouts ------------------------------------------------


@pytest.mark.parametrize(
    "algo, requested, n_envs, trained, note",
    [
        ("ppo", 1000, 8, 1024, "1,000 rounded up to one rollout of 8 × 128 (n_envs × n_steps)"),
        ("sac", 100, 8, 104, "100 rounded up to 13 collections of 8 × 1 (n_envs × train_freq)"),
    ],
)
def test_rounded_up_timesteps_are_reported_and_recorded(tmp_path, capsys, algo, requested, n_envs, trained, note):
    from agents.sb3 import load_agent

    argv = ["--algo", algo, "-n", str(requested), "--n-envs", str(n_envs), *QUIET_TRAIN, "-f", str(tmp_path), *TINY]
    if algo == "sac":  # SAC's Traction-v0 block is not a default (configs/experimental/sac.yml says why)
        argv += ["-c", str(Path(train.__file__).parent / "configs" / "experimental" / "sac.yml")]
    assert train.main(argv) == 0
    assert f"training to {trained:,} timesteps: {note}" in capsys.readouterr().out
    run = tmp_path / algo / "chassis_Traction-v0_1"
    config = yaml.safe_load((run / "config.yml").read_text())
    assert config["n_timesteps"] == requested and config["n_timesteps_rounded"] == trained
    assert load_agent(algo, run / "model.zip").model.num_timesteps == trained


def test_a_budget_of_whole_rollouts_is_not_reported_as_rounded(tmp_path, capsys):
    assert train.main(["-n", "1024", "--n-envs", "8", *QUIET_TRAIN, "-f", str(tmp_path), *TINY]) == 0
    assert "rounded up" not in capsys.readouterr().out
    config = yaml.safe_load((tmp_path / "ppo" / "chassis_Traction-v0_1" / "config.yml").read_text())
    assert config["n_timesteps_rounded"] == 1024


def test_runs_started_at_once_into_one_log_folder_get_a_folder_each(tmp_path, monkeypatch):
    """The second run proposes its folder before the first has created it (two processes started together): it
    must take the next one, not write its model and evaluations into the first run's."""
    resolve = train.resolve_run
    argv = ["-n", "64", "--n-envs", "2", *QUIET_TRAIN, "-f", str(tmp_path), *TINY]

    def resolve_then_let_another_run_start(args: Any, given: set[str]) -> dict[str, Any]:
        run = resolve(args, given)
        monkeypatch.setattr(train, "resolve_run", resolve)
        assert train.main([*argv, "--seed", "7"]) == 0  # it claims the folder this run proposed
        return run

    monkeypatch.setattr(train, "resolve_run", resolve_then_let_another_run_start)
    assert train.main([*argv, "--seed", "3"]) == 0
    folders = sorted((tmp_path / "ppo").iterdir())
    assert [f.name for f in folders] == ["chassis_Traction-v0_1", "chassis_Traction-v0_2"]
    assert [yaml.safe_load((f / "config.yml").read_text())["seed"] for f in folders] == [7, 3]
    assert [yaml.safe_load((f / "config.yml").read_text())["run_dir"] for f in folders] == [str(f) for f in folders]
    assert all((f / "model.zip").is_file() for f in folders)


def test_a_run_refused_before_it_writes_removes_its_folder_and_keeps_what_existed(tmp_path, capsys, monkeypatch):
    import agents.sb3

    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise agents.sb3.ConfigError("a block the model refuses")

    monkeypatch.setattr(agents.sb3, "build_model", refuse)
    (tmp_path / "ppo").mkdir()  # an earlier, empty algo folder: not the run's to remove
    argv = ["-n", "64", "--n-envs", "2", *QUIET_TRAIN, "-f", str(tmp_path), *TINY]
    assert exit_code(train.main, argv) == 2
    assert "a block the model refuses" in one_error_line(capsys.readouterr().err, "train.py")
    assert (tmp_path / "ppo").is_dir() and not any((tmp_path / "ppo").iterdir())


def test_a_dangling_link_at_the_proposed_folder_is_stepped_over(tmp_path):
    (tmp_path / "ppo").mkdir()
    (tmp_path / "ppo" / "chassis_Traction-v0_1").symlink_to(tmp_path / "nowhere")
    assert train.main(["-n", "64", "--n-envs", "2", *QUIET_TRAIN, "-f", str(tmp_path), *TINY]) == 0
    assert (tmp_path / "ppo" / "chassis_Traction-v0_2" / "model.zip").is_file()


# 5. SIGTERM: the saved statistics agree with the model ------------------------------------


def signal_inside_a_step(monkeypatch: pytest.MonkeyPatch, at_call: int, times: int = 1) -> None:
    """SIGTERM from inside VecNormalize.step_wait, after obs_rms took the step's observations
    and before SB3 counted the step: the worst moment for a checkpoint."""
    from stable_baselines3.common.vec_env import VecNormalize

    original = VecNormalize._update_reward
    calls = []

    def update_then_signal(self: VecNormalize, reward: Any) -> None:
        original(self, reward)
        calls.append(None)
        if len(calls) == at_call:
            for _ in range(times):
                signal.raise_signal(signal.SIGTERM)

    monkeypatch.setattr(VecNormalize, "_update_reward", update_then_signal)


def test_sigterm_inside_a_step_saves_statistics_that_match_the_model(tmp_path, monkeypatch, capsys):
    from agents.sb3 import load_agent

    signal_inside_a_step(monkeypatch, at_call=20)
    argv = ["-n", "100000", "--n-envs", "8", *QUIET_TRAIN, "-f", str(tmp_path), *TINY]
    assert exit_code(train.main, argv) == 130
    assert "checkpoint saved" in capsys.readouterr().out
    run = tmp_path / "ppo" / "chassis_Traction-v0_1"
    steps = load_agent("ppo", run / "model.zip").model.num_timesteps
    with open(run / "vecnormalize.pkl", "rb") as handle:
        stats = pickle.load(handle)
    # As on a normal save: obs_rms saw the reset's 8 observations and one per timestep.
    assert steps == 20 * 8
    assert stats.obs_rms.count == pytest.approx(1e-4 + 8 + steps)
    assert stats.ret_rms.count == pytest.approx(1e-4 + steps)


def test_a_second_signal_stops_at_once_without_a_checkpoint(tmp_path, monkeypatch, capsys):
    signal_inside_a_step(monkeypatch, at_call=5, times=2)
    argv = ["-n", "100000", "--n-envs", "8", *QUIET_TRAIN, "-f", str(tmp_path), *TINY]
    assert exit_code(train.main, argv) == 130
    out, err = capsys.readouterr()
    assert "without saving" in err
    assert not (tmp_path / "ppo" / "chassis_Traction-v0_1" / "model.zip").exists()


# 6. progress -------------------------------------------------------------------------------


class _Stream:
    def __init__(self, tty: bool):
        self.tty = tty

    def isatty(self) -> bool:
        return self.tty


def test_progress_follows_the_terminal_unless_forced():
    from agents.cli import want_progress

    assert want_progress(None, _Stream(True)) and not want_progress(None, _Stream(False))
    assert want_progress(True, _Stream(False)) and not want_progress(False, _Stream(True))


@pytest.mark.parametrize("module", [train, evaluate])
def test_progress_flags(module):
    parse = module.build_parser().parse_args
    assert parse([]).progress is None and parse(["--progress"]).progress and parse(["--no-progress"]).progress is False
    assert parse(["-P"]).progress


def run_in_pty(*args: str, timeout: float = 300) -> tuple[int, str]:
    """Run a CLI with stdout and stderr on a pseudo-terminal; (exit status, what it showed)."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 120, 0, 0))  # a fresh pty has 0 columns
    env = {**os.environ, "TERM": "xterm", "OMP_NUM_THREADS": "1"}
    command = [sys.executable, *args]
    proc = subprocess.Popen(command, cwd=ROOT, stdin=subprocess.DEVNULL, stdout=slave, stderr=slave, env=env)
    os.close(slave)
    chunks = []
    with contextlib.suppress(OSError):  # EIO once the child has closed the terminal
        while data := os.read(master, 65536):
            chunks.append(data)
    os.close(master)
    return proc.wait(timeout=timeout), b"".join(chunks).decode(errors="replace")


EVALUATE_TINY = ["evaluate.py", "--controllers", "src,full_throttle", "--episodes", "2", "--no-plots", *TINY]


def test_evaluate_shows_episode_progress_on_a_terminal(tmp_path):
    status, shown = run_in_pty(*EVALUATE_TINY, "--out", str(tmp_path / "out"))
    assert status == 0, shown
    assert "4/4" in shown and "episode" in shown


def test_evaluate_is_quiet_off_a_terminal_unless_forced(tmp_path):
    quiet = run_cli(*EVALUATE_TINY, "--out", str(tmp_path / "quiet"))
    assert quiet.returncode == 0 and "4/4" not in quiet.stdout + quiet.stderr
    forced = run_cli(*EVALUATE_TINY, "--out", str(tmp_path / "forced"), "--progress")
    assert forced.returncode == 0 and "4/4" in forced.stdout


def test_train_shows_a_progress_bar_on_a_terminal(tmp_path):
    status, shown = run_in_pty("train.py", "-n", "1000", "--n-envs", "8", *QUIET_TRAIN, "-f", str(tmp_path), *TINY)
    assert status == 0, shown
    assert "1,024/1,024" in shown or "1024/1024" in shown, shown  # the bar counts the rounded-up budget


def test_train_is_quiet_off_a_terminal_and_forced_progress_works(tmp_path):
    tiny_run = ["train.py", "-n", "1024", "--n-envs", "8", *QUIET_TRAIN, *TINY]
    quiet = run_cli(*tiny_run, "-f", str(tmp_path / "quiet"))
    assert quiet.returncode == 0 and "1024/1024" not in quiet.stdout + quiet.stderr
    forced = run_cli(*tiny_run, "-f", str(tmp_path / "forced"), "--progress")
    assert forced.returncode == 0 and ("1024/1024" in forced.stdout or "1,024/1,024" in forced.stdout), forced.stdout


# 7. TensorBoard, an optional extra ---------------------------------------------------------


def test_tensorboard_is_a_declared_extra():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert any(req.startswith("tensorboard") for req in extras["tensorboard"])


def test_tensorboard_log_without_tensorboard_is_one_line(tmp_path, capsys, monkeypatch):
    forbid("agents.sb3:make_vec_env", monkeypatch=monkeypatch)
    monkeypatch.setattr(train, "tensorboard_installed", lambda: False)
    argv = ["-n", "64", "-f", str(tmp_path / "logs"), "--tensorboard-log", str(tmp_path / "tb"), *TINY]
    assert exit_code(train.main, argv) == 2
    assert ".[tensorboard]" in one_error_line(capsys.readouterr().err, "train.py")
    assert not (tmp_path / "logs").exists() and not (tmp_path / "tb").exists()


# 8. env keywords, configs, models ----------------------------------------------------------


@pytest.mark.parametrize("kwarg", ["friction_map:[]", "scenario:[]"])
@pytest.mark.parametrize(
    "argv",
    [
        ["evaluate.py", "--controllers", "bang_bang_uniform", "--episodes", "1"],
        ["train.py", "-n", "64", "--n-envs", "2", *QUIET_TRAIN],
    ],
)
def test_env_kwargs_that_fail_the_env_are_one_line(tmp_path, argv, kwarg):
    out = ["--out", str(tmp_path / "out")] if argv[0] == "evaluate.py" else ["-f", str(tmp_path / "out")]
    result = run_cli(*argv, "--env", "chassis/MinimumTime-v0", "--env-kwargs", kwarg, *out)
    assert result.returncode == 2, result.stderr
    assert "chassis/MinimumTime-v0" in one_error_line(result.stderr, argv[0])


def refuse_at_reset(monkeypatch: pytest.MonkeyPatch, duration: float, rows: int | None = None) -> None:
    """Make the env refuse `duration` (with `rows` sub-envs, or any) only when it resets, as a
    keyword that a reset draws from would: building it succeeds."""
    from envs.batched import TaskVectorEnv

    original = TaskVectorEnv.reset

    def reset(self: TaskVectorEnv, *, seed: Any = None, options: dict | None = None) -> Any:
        if self.config.get("duration") == duration and rows in (None, self.num_envs):
            raise ValueError(f"duration={duration} is invalid: only a reset can tell")
        return original(self, seed=seed, options=options)

    monkeypatch.setattr(TaskVectorEnv, "reset", reset)


@pytest.mark.parametrize("rows", [2, 3], ids=["training env", "evaluation env"])
def test_train_env_kwargs_that_fail_only_at_reset_are_one_line(tmp_path, capsys, monkeypatch, rows):
    forbid("agents.sb3:build_model", monkeypatch=monkeypatch)
    refuse_at_reset(monkeypatch, 0.25, rows)
    argv = ["-n", "64", "--n-envs", "2", "--eval-freq", "64", "--eval-episodes", "3", "-f", str(tmp_path / "logs")]
    argv += ["--env-kwargs", "duration:0.25"]
    assert exit_code(train.main, argv) == 2
    assert "only a reset can tell" in one_error_line(capsys.readouterr().err, "train.py")
    assert not (tmp_path / "logs").exists()


def test_evaluate_env_kwargs_that_fail_only_at_reset_are_one_line(tmp_path, capsys, monkeypatch):
    forbid("agents.scoreboard:rollout", monkeypatch=monkeypatch)  # refused before any episode
    refuse_at_reset(monkeypatch, 0.25)
    argv = ["--controllers", "src", "--episodes", "1", "--out", str(tmp_path / "out"), "--env-kwargs", "duration:0.25"]
    assert exit_code(evaluate.main, argv) == 2
    assert "only a reset can tell" in one_error_line(capsys.readouterr().err, "evaluate.py")
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def untrained_agent(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A run folder with an untrained Traction-v0 PPO model (no config.yml yet)."""
    from stable_baselines3 import PPO

    from agents.sb3 import make_vec_env

    folder = tmp_path_factory.mktemp("agent")
    venv = make_vec_env("chassis/Traction-v0", 2, 0, {"duration": 0.1})
    PPO("MlpPolicy", venv, n_steps=8, batch_size=16, device="cpu").save(folder / "model.zip")
    return folder


def agent_with_config(untrained_agent: Path, tmp_path: Path, config_text: str) -> Path:
    folder = tmp_path / "agent"
    folder.mkdir()
    (folder / "model.zip").write_bytes((untrained_agent / "model.zip").read_bytes())
    (folder / "config.yml").write_text(config_text)
    return folder


@pytest.mark.parametrize(
    "env_id, config_text, message",
    [
        ("chassis/Traction-v0", "algo: [ppo\n", "config.yml"),
        ("chassis/Traction-v0", "- just\n- a list\n", "config.yml"),
        ("chassis/Traction-v0", "residual: {scale: 0.1}\n", "residual"),
        ("chassis/PreviewSuspension-v0", "env_kwargs: {preview_points: -3}\n", "preview_points"),
        ("chassis/StickSlip-v0", "env_kwargs: {}\n", "observation"),
    ],
)
def test_agent_run_folders_that_cannot_be_scored_are_one_line(
    untrained_agent, tmp_path, capsys, monkeypatch, env_id, config_text, message
):
    forbid("agents.scoreboard:rollout", monkeypatch=monkeypatch)  # refused before any episode
    folder = agent_with_config(untrained_agent, tmp_path, config_text)
    argv = ["--env", env_id, "--controllers", "none", "--agent", f"ppo={folder}", "--episodes", "1"]
    argv += ["--out", str(tmp_path / "out")]
    assert exit_code(evaluate.main, argv) == 2
    assert message in one_error_line(capsys.readouterr().err, "evaluate.py")
    assert not (tmp_path / "out").exists()


def test_a_corrupt_normalisation_pickle_is_one_line(untrained_agent, tmp_path, capsys):
    folder = agent_with_config(untrained_agent, tmp_path, "env_kwargs: {}\n")
    (folder / "vecnormalize.pkl").write_bytes(b"not a pickle")
    argv = ["--controllers", "none", "--agent", f"ppo={folder}", "--episodes", "1", "--out", str(tmp_path / "out")]
    assert exit_code(evaluate.main, argv) == 2
    assert "vecnormalize.pkl" in one_error_line(capsys.readouterr().err, "evaluate.py")


@pytest.mark.parametrize(
    "argv, message",
    [
        (["evaluate.py", "--controllers", "none", "--agent", "ppo=EMPTY"], "no best_model.zip or model.zip"),
        (["train.py", "--resume", "EMPTY"], "no config.yml"),
        (["train.py", "-c", "MALFORMED"], "not valid YAML"),
        (["train.py", "--resume", "MALFORMED_RUN"], "not valid YAML"),
        (["train.py", "--device", "warp9"], "--device"),
        (["evaluate.py", "--device", "warp9"], "--device"),
    ],
)
def test_missing_or_malformed_inputs_are_one_line(tmp_path, argv, message):
    (tmp_path / "EMPTY").mkdir()
    (tmp_path / "MALFORMED").write_text("chassis/Traction-v0: {n_envs: [1,\n")
    (tmp_path / "MALFORMED_RUN").mkdir()
    (tmp_path / "MALFORMED_RUN" / "config.yml").write_text("algo: [ppo\n")
    argv = [str(tmp_path / a) if a in ("EMPTY", "MALFORMED", "MALFORMED_RUN") else a for a in argv]
    argv = [a.replace("EMPTY", str(tmp_path / "EMPTY")) if a.startswith("ppo=") else a for a in argv]
    out = ["--out", str(tmp_path / "out")] if argv[0] == "evaluate.py" else ["-f", str(tmp_path / "out")]
    result = run_cli(*argv, *out)
    assert result.returncode == 2
    assert message in one_error_line(result.stderr, argv[0])
    assert not (tmp_path / "out").exists()


# 9. interrupts leave no half-written outputs ------------------------------------------------

INTERRUPTED_EVALUATE = """
import os, signal, sys, time
import agents.plots, evaluate

def interrupted(board, folder, episode=0):
    (folder / "summary.png").write_bytes(b"half a picture")
    {how}

agents.plots.plot_scoreboard = interrupted
sys.exit(evaluate.main(sys.argv[1:]))
"""


@pytest.mark.parametrize("how", ["raise KeyboardInterrupt", "os.kill(os.getpid(), signal.SIGTERM); time.sleep(30)"])
def test_an_interrupt_while_writing_leaves_nothing_behind(tmp_path, how):
    out = tmp_path / "out"
    script = INTERRUPTED_EVALUATE.format(how=how)
    result = run_cli("-c", script, "--controllers", "src", "--episodes", "1", "--out", str(out), *TINY)
    assert result.returncode == 130, result.stderr
    assert "interrupted" in one_error_line(result.stderr, "evaluate.py")
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [], "a temporary folder was left behind"


def test_an_existing_scoreboard_survives_an_interrupt(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "scoreboard.md").write_text("the previous scoreboard\n")
    script = INTERRUPTED_EVALUATE.format(how="raise KeyboardInterrupt")
    result = run_cli("-c", script, "--controllers", "src", "--episodes", "1", "--out", str(out), *TINY)
    assert result.returncode == 130
    assert sorted(p.name for p in out.iterdir()) == ["scoreboard.md"]
    assert (out / "scoreboard.md").read_text() == "the previous scoreboard\n"


INTERRUPTED_RENAMES = """
import os, signal, sys
import agents.scoreboard, evaluate

replace = os.replace

def replace_then_interrupt(src, dst):
    replace(src, dst)
    signal.raise_signal(signal.SIGINT)

agents.scoreboard.os.replace = replace_then_interrupt
sys.exit(evaluate.main(sys.argv[1:]))
"""


def test_an_interrupt_during_the_renames_waits_for_the_whole_set(tmp_path):
    out = tmp_path / "out"
    argv = ["--controllers", "src", "--episodes", "1", "--no-plots", "--out", str(out), *TINY]
    result = run_cli("-c", INTERRUPTED_RENAMES, *argv)
    assert result.returncode == 130, result.stderr
    assert "interrupted" in one_error_line(result.stderr, "evaluate.py")
    assert sorted(p.name for p in out.iterdir()) == ["scoreboard.csv", "scoreboard.md"]
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


# 10. --resume keeps the run's configuration ------------------------------------------------


@pytest.fixture(scope="module")
def resumable_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real run of one tiny rollout: PPO, Traction-v0, seed 0, 2 envs, duration 0.1."""
    logs = tmp_path_factory.mktemp("resumable")
    assert train.main(["-n", "256", "--n-envs", "2", *QUIET_TRAIN, "-f", str(logs), *TINY]) == 0
    return logs / "ppo" / "chassis_Traction-v0_1"


def copy_of_run(run: Path, tmp_path: Path, residual: dict[str, Any] | None = None) -> Path:
    """A copy of the run folder (a refused resume must leave it as it was), optionally made a
    residual run."""
    import shutil

    copy = tmp_path / "logs" / "ppo" / run.name
    shutil.copytree(run, copy)
    if residual is not None:
        config = yaml.safe_load((copy / "config.yml").read_text())
        (copy / "config.yml").write_text(yaml.safe_dump({**config, "residual": residual}, sort_keys=False))
    return copy


def other_conf(path: Path) -> Path:
    """configs/ppo.yml with another n_steps for Traction-v0."""
    conf = yaml.safe_load((ROOT / "configs" / "ppo.yml").read_text())
    conf["chassis/Traction-v0"]["n_steps"] = 64
    path.write_text(yaml.safe_dump(conf))
    return path


RESUME_CONFLICTS = [
    (["--algo", "sac"], "--algo sac differs from the run's ppo"),
    (["--env", "chassis/Cornering-v0"], "--env chassis/Cornering-v0 differs from the run's chassis/Traction-v0"),
    (["--seed", "7"], "--seed 7 differs from the run's 0"),
    (["--n-envs", "4"], "--n-envs 4 differs from the run's 2"),
    (["--env-kwargs", "duration:0.2"], "--env-kwargs duration:0.2 differs from the run's duration:0.1"),
    (["--env-kwargs", "duration:0.1", "surface:'snow'"], "--env-kwargs surface:'snow' differs from the run's"),
    (["-c", "OTHER_CONF"], "(n_steps: 64) differs from the run's n_steps: 128"),
    (["--residual", "src"], "--residual src differs from the run's none"),
    (["--residual-scale", "0.2"], "--residual-scale 0.2 differs from the run's none"),
    (["-f", "OTHER_LOGS"], "--log-folder"),
]


@pytest.mark.parametrize("flags, message", RESUME_CONFLICTS, ids=[" ".join(f) for f, _ in RESUME_CONFLICTS])
def test_resume_refuses_flags_that_differ_from_the_run(resumable_run, tmp_path, capsys, monkeypatch, flags, message):
    forbid("train:train", "agents.sb3:make_vec_env", monkeypatch=monkeypatch)
    run = copy_of_run(resumable_run, tmp_path)
    config = (run / "config.yml").read_text()
    swap = {"OTHER_CONF": str(other_conf(tmp_path / "other.yml")), "OTHER_LOGS": str(tmp_path / "other_logs")}
    assert exit_code(train.main, ["--resume", str(run), *[swap.get(f, f) for f in flags]]) == 2
    line = one_error_line(capsys.readouterr().err, "train.py")
    assert message in line and str(run) in line
    assert (run / "config.yml").read_text() == config


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--residual", "full_throttle"], "--residual full_throttle differs from the run's src"),
        (["--residual-scale", "0.2"], "--residual-scale 0.2 differs from the run's 0.1"),
        ([], None),  # not refused for a flag: it reaches the env check, which has no such model
    ],
)
def test_resume_of_a_residual_run_refuses_another_baseline_or_scale(
    resumable_run, tmp_path, capsys, monkeypatch, flags, message
):
    forbid("train:train", "agents.sb3:make_vec_env", monkeypatch=monkeypatch)

    def checked(run: dict[str, Any], score_episodes: int) -> None:
        raise train.CliError("checked")

    monkeypatch.setattr(train, "check_run", checked)
    run = copy_of_run(resumable_run, tmp_path, residual={"baseline": "src", "scale": 0.1})
    assert exit_code(train.main, ["--resume", str(run), "--residual", "src", "--residual-scale", "0.1", *flags]) == 2
    line = one_error_line(capsys.readouterr().err, "train.py")
    assert message in line if message else line.endswith("checked")


@pytest.mark.parametrize("residual", [{"scale": 0.1}, {"baseline": "src"}, "src", {"baseline": "src", "scale": "big"}])
def test_resume_of_a_run_with_a_malformed_residual_is_one_line(resumable_run, tmp_path, capsys, monkeypatch, residual):
    forbid("train:train", "agents.sb3:make_vec_env", monkeypatch=monkeypatch)
    run = copy_of_run(resumable_run, tmp_path, residual=residual)
    assert exit_code(train.main, ["--resume", str(run)]) == 2
    line = one_error_line(capsys.readouterr().err, "train.py")
    assert "config.yml" in line and "residual" in line


def test_a_residual_scale_without_a_residual_is_refused(tmp_path, capsys, monkeypatch):
    forbid("train:train", "agents.sb3:make_vec_env", monkeypatch=monkeypatch)
    assert exit_code(train.main, ["--residual-scale", "0.2", "-f", str(tmp_path / "logs"), *TINY]) == 2
    assert "--residual-scale" in one_error_line(capsys.readouterr().err, "train.py")
    assert not (tmp_path / "logs").exists()


def test_resume_accepts_the_run_s_own_values_and_a_new_budget(resumable_run, capsys):
    from agents.sb3 import load_agent

    logs = resumable_run.parent.parent
    same = ["--algo", "ppo", "--env", "chassis/Traction-v0", "--seed", "0", "--n-envs", "2", *TINY]
    same += ["-c", str(ROOT / "configs" / "ppo.yml"), "-f", str(logs)]
    changeable = ["-n", "512", "--no-progress", "--device", "cpu", "--time-budget", "600", *QUIET_TRAIN]
    assert train.main(["--resume", str(resumable_run), *same, *changeable]) == 0
    assert load_agent("ppo", resumable_run / "model.zip").model.num_timesteps == 512
    config = yaml.safe_load((resumable_run / "config.yml").read_text())
    assert config["n_timesteps"] == 512 and config["resumed"] == 1


# 11. a run folder's config.yml read by agents.residual -------------------------------------


def run_folder(tmp_path: Path, config_text: str | None) -> Path:
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "model.zip").write_bytes(b"")
    if config_text is not None:
        (folder / "config.yml").write_text(config_text)
    return folder


@pytest.mark.parametrize(
    "config_text, message",
    [
        ("algo: [ppo\n", "not valid YAML"),
        ("- just\n- a list\n", "mapping"),
        (b"\xff\xfe".decode("latin-1"), "cannot be read"),
    ],
)
def test_run_config_of_a_malformed_config_is_one_line(tmp_path, config_text, message):
    from agents.cli import CliError
    from agents.residual import residual_of_run, run_config

    folder = run_folder(tmp_path, None)
    (folder / "config.yml").write_bytes(config_text.encode("latin-1"))
    for read in (run_config, residual_of_run):
        with pytest.raises(CliError) as caught:
            read(folder / "model.zip")
        assert "\n" not in str(caught.value)
        assert str(folder / "config.yml") in str(caught.value) and message in str(caught.value)


@pytest.mark.parametrize(
    "residual, message",
    [
        ({"scale": 0.1}, "baseline"),
        ({"baseline": "src"}, "scale"),
        ("src", "a mapping"),
        ({"baseline": "src", "scale": "big"}, "scale"),
        ({"baseline": "src", "scale": True}, "scale"),
        ({"baseline": 3, "scale": 0.1}, "baseline"),
    ],
)
def test_residual_of_run_with_an_incomplete_residual_is_one_line(tmp_path, residual, message):
    from agents.cli import CliError
    from agents.residual import residual_of_run

    folder = run_folder(tmp_path, yaml.safe_dump({"algo": "ppo", "residual": residual}))
    with pytest.raises(CliError) as caught:
        residual_of_run(folder)
    assert str(folder / "config.yml") in str(caught.value) and message in str(caught.value)
    assert "\n" not in str(caught.value)


@pytest.mark.parametrize(
    "config_text, spec",
    [
        (None, None),
        ("algo: ppo\n", None),
        ("residual: null\n", None),
        ("residual: {baseline: src, scale: 0.1}\n", ("src", 0.1)),
        ("residual: {baseline: src, scale: 1}\n", ("src", 1.0)),
    ],
)
def test_residual_of_run_reads_what_train_wrote(tmp_path, config_text, spec):
    from agents.residual import ResidualSpec, residual_of_run

    folder = run_folder(tmp_path, config_text)
    expected = None if spec is None else ResidualSpec(*spec)
    assert residual_of_run(folder) == expected and residual_of_run(folder / "model.zip") == expected
