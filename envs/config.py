"""Keyword configuration shared by the environments (DESIGN §1 Configuration).

An environment declares `default_config()` (highway-env style) and named scenarios that
override some keys; user keywords override both. Every key has a validator, so an unknown key
or an out-of-range value fails at construction with a ValueError naming key, value and the
allowed range or choices.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping, Sequence

Validator = Callable[[str, Any], Any]


def _fail(key: str, value: Any, allowed: str) -> None:
    raise ValueError(f"{key}={value!r} is invalid: expected {allowed}")


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def number(low: float, high: float, *, low_open: bool = False, integer: bool = False) -> Validator:
    """A finite number in [low, high] (or (low, high] with low_open)."""

    def check(key: str, value: Any) -> Any:
        ok = _is_number(value) and (value > low if low_open else value >= low) and value <= high
        if integer:
            ok = ok and float(value).is_integer()
        if not ok:
            bracket = "(" if low_open else "["
            _fail(key, value, f"{'an integer' if integer else 'a number'} in {bracket}{low}, {high}]")
        return int(value) if integer else float(value)

    return check


def number_or_range(low: float, high: float) -> Validator:
    """A number, or a (lo, hi) pair drawn uniformly per episode, within [low, high]."""
    single = number(low, high)

    def check(key: str, value: Any) -> Any:
        if isinstance(value, (list, tuple)):
            if len(value) != 2:
                _fail(key, value, f"a number or a (lo, hi) pair within [{low}, {high}]")
            lo, hi = single(key, value[0]), single(key, value[1])
            if lo > hi:
                _fail(key, value, "a (lo, hi) pair with lo <= hi")
            return (lo, hi)
        v = single(key, value)
        return (v, v)

    return check


def choice(options: Sequence[Any]) -> Validator:
    def check(key: str, value: Any) -> Any:
        if value not in options:
            _fail(key, value, f"one of {list(options)}")
        return value

    return check


def optional(inner: Validator) -> Validator:
    def check(key: str, value: Any) -> Any:
        return None if value is None else inner(key, value)

    return check


def speed_window(key: str, value: Any) -> Any:
    if value is None:
        return None
    if not (isinstance(value, (list, tuple)) and len(value) == 2 and all(_is_number(v) for v in value)):
        _fail(key, value, "None or a (v_low, v_high) pair in m/s")
    if not 0.0 <= value[0] < value[1]:
        _fail(key, value, "0 <= v_low < v_high")
    return (float(value[0]), float(value[1]))


def interval_map(third: Callable[[str, Any, Any], Any], third_name: str) -> Validator:
    """None or a list of (x_start, x_end, X) road intervals with x_start < x_end; X is
    checked and converted by third(key, whole_value, X) (a surface, a μmax…)."""

    def check(key: str, value: Any) -> Any:
        if value is None:
            return None
        if not isinstance(value, (list, tuple)):
            _fail(key, value, f"a list of (x_start, x_end, {third_name})")
        entries = []
        for entry in value:
            ok = isinstance(entry, (list, tuple)) and len(entry) == 3 and all(_is_number(x) for x in entry[:2])
            if not ok or not entry[0] < entry[1]:
                _fail(key, value, f"entries (x_start, x_end, {third_name}) with x_start < x_end")
            entries.append((float(entry[0]), float(entry[1]), third(key, value, entry[2])))
        return tuple(entries)

    return check


def _vehicle_params(key: str, value: Any) -> Any:
    if value is not None and not isinstance(value, dict):
        _fail(key, value, "None or a dict of VehicleParams fields")
    return value


#: Defaults and validators of the car keywords every longitudinal env shares.
VEHICLE_DEFAULTS: dict[str, Any] = {"vehicle": "fpev2_kanon", "vehicle_params": None, "drive": None}
VEHICLE_VALIDATORS: dict[str, Validator] = {
    "vehicle": choice(("fpev2_kanon", "e_runner")),
    "vehicle_params": _vehicle_params,
    "drive": optional(choice(("4wd", "fwd", "rwd"))),
}


def build_vehicle(config: Mapping[str, Any]) -> Any:
    """The VehicleParams of a validated config: preset, field overrides, drive layout."""
    from envs.core.presets import vehicle_from_config

    vehicle = vehicle_from_config(config["vehicle"], config["vehicle_params"])
    return vehicle if config["drive"] is None else vehicle.with_drive(config["drive"])


def check_rates(env_name: str, config: Mapping[str, Any]) -> None:
    """simulation_frequency must be a whole multiple of policy_frequency (highway-env style)."""
    if config["simulation_frequency"] % config["policy_frequency"]:
        raise ValueError(
            f"{env_name}: simulation_frequency={config['simulation_frequency']} is invalid: expected a multiple of "
            f"policy_frequency={config['policy_frequency']}"
        )


def resolve_config(
    env_name: str,
    defaults: Mapping[str, Any],
    validators: Mapping[str, Validator],
    scenarios: Mapping[str, Mapping[str, Any]],
    kwargs: Mapping[str, Any],
) -> dict[str, Any]:
    """defaults ← scenario ← kwargs, each key validated. Raises ValueError on bad input."""
    unknown = sorted(set(kwargs) - set(defaults))
    if unknown:
        raise ValueError(f"{env_name}: unknown keyword(s) {unknown}; allowed: {sorted(defaults)}")
    scenario = kwargs.get("scenario", defaults["scenario"])
    if scenario not in scenarios:
        raise ValueError(f"{env_name}: scenario={scenario!r} is invalid: expected one of {sorted(scenarios)}")
    merged = {**defaults, **scenarios[scenario], **kwargs}
    resolved = {}
    for key, value in merged.items():
        try:
            resolved[key] = validators[key](key, value)
        except ValueError as err:
            raise ValueError(f"{env_name}: {err}") from None
    return resolved
