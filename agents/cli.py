"""Command-line helpers shared by train.py and evaluate.py."""

from __future__ import annotations

import argparse
import ast
from typing import Any


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


class StoreDict(argparse.Action):
    """rl-zoo syntax `--env-kwargs key:value …`; each value is a Python literal.

    Example: `--env-kwargs surface:'snow' friction_map:[(10,20,0.2)] duration:2.0`.
    """

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any, option_string: str | None = None) -> None:
        try:
            setattr(namespace, self.dest, parse_kwargs(values, option_string or self.dest))
        except ValueError as err:
            parser.error(str(err))


def parse_kwargs(items: list[str], flag: str = "--env-kwargs") -> dict[str, Any]:
    result: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition(":")
        if not sep or not key:
            raise ValueError(f"{flag} expects key:value, got {item!r}")
        try:
            result[key] = ast.literal_eval(text)
        except (ValueError, SyntaxError):
            raise ValueError(f"{flag} {key}: {text!r} is not a Python literal (quote strings: {key}:'{text}')") from None
    return result


def check_env_kwargs(env_id: str, env_kwargs: dict[str, Any]) -> None:
    """Build the env once so a bad id or keyword fails, as a CliError, before any work."""
    import gymnasium as gym

    import envs

    if env_id not in gym.registry:
        raise CliError(f"unknown env id {env_id!r}; registered chassis envs: {', '.join(envs.ENVIRONMENTS)}")
    try:
        gym.make_vec(env_id, num_envs=1, vectorization_mode="vector_entry_point", **env_kwargs).close()
    except (ValueError, TypeError) as err:
        raise CliError(f"invalid env kwargs for {env_id}: {err}") from None
