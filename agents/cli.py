"""Command-line helpers shared by train.py and evaluate.py.

Every user error ends the same way: one line `<prog>: error: <problem>` on stderr, exit
status 2, nothing written. An interrupt ends with status 130 and leaves no half-written file.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import copy
import os
import signal
import sys
import tempfile
import threading
from pathlib import Path
from typing import Any, Iterator, NoReturn, TextIO

from envs.batched import SEED_LIMIT  # the envs' seed rule: integers in [0, 2**64)

EXIT_USAGE = 2
#: The algorithms train.py, the suites and `leaderboard.py tune` accept: agents.sb3.ALGORITHMS'
#: keys, named here so that parsing a command line does not import torch.
ALGORITHM_NAMES = ("ppo", "sac", "ppo_lstm", "tqc", "crossq")
EXIT_INTERRUPTED = 130


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


def one_line(message: object) -> str:
    """A message on one line (YAML and SB3 errors span several)."""
    return " ".join(str(message).split())


def report(prog: str, err: object, status: int = EXIT_USAGE) -> int:
    """Print a user error (or an interrupt) as one line on stderr; returns `status`."""
    print(f"{prog}: error: {one_line(err)}", file=sys.stderr)
    return status


class OneLineParser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage block); --help prints the full usage as usual."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {one_line(message)} (see {self.prog} --help)\n")


def given_options(parser: argparse.ArgumentParser, argv: list[str] | None = None) -> set[str]:
    """The dests of the options given on the command line, whatever their values: `argv`
    parsed again with every default suppressed, so an option given with its default value
    still counts as given (a default alone cannot tell)."""
    shadow = copy.deepcopy(parser)  # the caller's parser keeps its defaults
    for action in shadow._actions:
        action.default = argparse.SUPPRESS
    return set(vars(shadow.parse_args(argv)))


def seed_type(text: str) -> int:
    """argparse type of a seed flag: a decimal integer in [0, 2**64)."""
    if not text.isdecimal() or not int(text) < SEED_LIMIT:
        raise argparse.ArgumentTypeError(f"{text!r} is not a seed: expected an integer in [0, 2**64)")
    return int(text)


def count_or_config(text: str) -> int:
    """argparse type of a count flag: an integer >= 1, or -1 for the config's value (rl-zoo's
    convention); 0 or other negatives would silently mean the config's value, so they are refused."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1 and value != -1:
        raise argparse.ArgumentTypeError(f"{value} is invalid: expected an integer >= 1 (or -1: the config's value)")
    return value


def check_seed_range(flag: str, first: int, count: int) -> None:
    """Seeds first … first + count − 1 must all be valid seeds."""
    if first + count > SEED_LIMIT:
        raise CliError(f"{flag} {first}: its {count} seeds {first}…{first + count - 1} go past 2**64 − 1")


def add_progress_flags(parser: argparse.ArgumentParser, what: str) -> None:
    parser.add_argument(
        "-P",
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help=f"show a progress bar of the {what} (default: only when stdout is a terminal)",
    )


def want_progress(choice: bool | None, stream: TextIO | None = None) -> bool:
    """--progress / --no-progress if given, else whether `stream` (stdout) is a terminal."""
    if choice is not None:
        return choice
    stream = sys.stdout if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


def check_output_folder(path: str | os.PathLike, flag: str, staged_beside: bool = False) -> None:
    """Refuse, before any work, an output folder that could not be created or written: a
    regular file on its path, or no write permission where its first missing part would be
    made. `staged_beside`: the files are staged in the folder's parent, which needs the same."""
    path = Path(path)
    # The deepest part that exists (a dangling link counts: mkdir cannot pass it); the root always does.
    existing = next(p for p in (path, *path.parents) if p.exists() or p.is_symlink())
    if not existing.is_dir():
        where = "it exists and" if existing == path else f"{existing} on its path"
        raise CliError(f"{flag} {path}: {where} is not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise CliError(f"{flag} {path}: no permission to write in {existing}")
    try:  # root passes os.access everywhere, and some file systems (/proc, read-only mounts) still refuse
        os.rmdir(tempfile.mkdtemp(dir=existing, prefix=".write-probe."))
    except OSError as err:
        raise CliError(f"{flag} {path}: cannot write in {existing}: {err.strerror}") from None
    if staged_beside and existing == path:
        check_output_folder(path.absolute().parent, flag)


def check_device(device: str, flag: str = "--device") -> None:
    """A torch device this machine has: 'auto', 'cpu', 'cuda', 'cuda:1', …"""
    import torch

    if device == "auto":
        return
    try:
        parsed = torch.device(device)
    except RuntimeError as err:
        raise CliError(f"{flag} {device!r}: {err}") from None
    if parsed.type == "cuda" and not torch.cuda.is_available():
        raise CliError(f"{flag} {device!r}: no CUDA device is available here (use cpu or auto)")


def set_signal_handlers(handler: Any) -> dict[int, Any]:
    """Install `handler` for SIGINT and SIGTERM; the previous handlers. Off the main thread (a Ray Tune
    trial runs its function in a thread) nothing is installed: Python delivers signals to the main
    thread only, whose owner decides, and a killed trial resumes from its checkpoint."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    return {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM (schedulers, `kill`) and SIGINT both raise KeyboardInterrupt while inside, so
    `finally` clean-ups run. SIGINT is installed explicitly: a job started in the background
    of a non-interactive shell has it ignored, and Python then never raises KeyboardInterrupt."""

    def interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    previous = set_signal_handlers(interrupt)
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


@contextlib.contextmanager
def signals_deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back while inside (a set of renames that must all happen);
    a signal that came meanwhile is delivered on leaving."""
    held = {signal.SIGINT, signal.SIGTERM}
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def load_run_config(path: Path, what: str) -> dict[str, Any]:
    """A run's config.yml as a mapping; CliError (naming `what`) if it is not valid YAML or
    not a mapping."""
    import yaml

    try:
        run = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:  # one line: library callers get no report() to flatten it
        raise CliError(f"{what}: {path} is not valid YAML: {one_line(err)}") from None
    except (OSError, UnicodeDecodeError) as err:
        raise CliError(f"{what}: {path} cannot be read: {one_line(err)}") from None
    if not isinstance(run, dict):
        raise CliError(f"{what}: {path} is not a train.py run configuration (a mapping of keys)")
    return run


class StoreDict(argparse.Action):
    """rl-zoo syntax `--env-kwargs key:value …`; each value is a Python literal.

    Example: `--env-kwargs surface:'snow' friction_map:[(10,20,0.2)] duration:2.0`.
    """

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        try:
            setattr(namespace, self.dest, parse_kwargs(values, option_string or self.dest))
        except ValueError as err:
            parser.error(str(err))


def add_env_kwargs_flag(
    parser: argparse.ArgumentParser, help: str = "env keywords as Python literals, e.g. surface:'snow'"
) -> None:
    """The rl-zoo flag `--env-kwargs key:value …` (see StoreDict)."""
    parser.add_argument("--env-kwargs", nargs="+", action=StoreDict, default={}, metavar="KEY:VALUE", help=help)


def parse_kwargs(items: list[str], flag: str = "--env-kwargs") -> dict[str, Any]:
    result: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition(":")
        if not sep or not key:
            raise ValueError(f"{flag} expects key:value, got {item!r}")
        try:
            result[key] = ast.literal_eval(text)
        except (ValueError, SyntaxError):
            raise ValueError(
                f"{flag} {key}: {text!r} is not a Python literal (quote strings: {key}:'{text}')"
            ) from None
    return result


def check_env_kwargs(env_id: str, env_kwargs: dict[str, Any]) -> tuple[Any, Any]:
    """Build the env once so a bad id or keyword fails, as a CliError, before any work.
    Returns its single observation and action spaces. (Errors that only a reset shows are
    caught where the envs are first reset: `agents.sb3.make_vec_env`, `agents.scoreboard`.)"""
    import gymnasium as gym

    import envs

    if env_id not in gym.registry:
        raise CliError(f"unknown env id {env_id!r}; registered chassis envs: {', '.join(envs.ENVIRONMENTS)}")
    try:
        env = gym.make_vec(env_id, num_envs=1, vectorization_mode="vector_entry_point", **env_kwargs)
    except (ValueError, TypeError) as err:
        raise CliError(f"invalid env kwargs for {env_id}: {err}") from None
    env.close()
    return env.single_observation_space, env.single_action_space
