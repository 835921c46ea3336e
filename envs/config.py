"""Keyword configuration shared by the environments (docs/design.md#input-contract).

An environment declares `default_config()` (highway-env style) and named scenarios that
override some keys; user keywords override both. Every key has a validator, so an unknown key
or an out-of-range value fails at construction with a ValueError naming key, value and the
allowed range or choices.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np

Validator = Callable[[str, Any], Any]

#: Memory a keyword-sized buffer of one sub-env may take before construction refuses it.
ROW_MEMORY_LIMIT = 1 << 30


@dataclass(frozen=True)
class Domain:
    """What a validator accepts, for documentation and for property-based tests.

    kind: "number" (low..high, `integer`, `low_open`), "number_or_range" (a number or a
    (lo, hi) pair within low..high), "choice" (`options`), "optional" (None or `inner`),
    "fields" (a dict of named numbers, `fields`), or "examples" (anything else: `examples`
    lists valid values a test may use).
    """

    kind: str
    low: float = -math.inf
    high: float = math.inf
    integer: bool = False
    low_open: bool = False
    options: tuple = ()
    inner: "Domain | None" = None
    fields: tuple[tuple[str, "Domain"], ...] = ()
    examples: tuple = ()


def with_domain(validator: Validator, domain: Domain) -> Validator:
    """Attach `domain` to a validator function (read back with domain_of)."""
    validator.domain = domain  # type: ignore[attr-defined]
    return validator


def domain_of(validator: Validator) -> Domain | None:
    return getattr(validator, "domain", None)


def _fail(key: str, value: Any, allowed: str) -> None:
    raise ValueError(f"{key}={value!r} is invalid: expected {allowed}")


def is_finite_number(value: Any) -> bool:
    """A finite real number: Python or numpy int or float, not a bool."""
    real = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))
    return real and math.isfinite(value)


def number(low: float, high: float, *, low_open: bool = False, integer: bool = False) -> Validator:
    """A finite number in [low, high] (or (low, high] with low_open)."""

    def check(key: str, value: Any) -> Any:
        ok = is_finite_number(value) and (value > low if low_open else value >= low) and value <= high
        if integer:
            ok = ok and float(value).is_integer()
        if not ok:
            bracket = "(" if low_open else "["
            _fail(key, value, f"{'an integer' if integer else 'a number'} in {bracket}{low}, {high}]")
        return int(value) if integer else float(value)

    return with_domain(check, Domain("number", low, high, integer=integer, low_open=low_open))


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

    return with_domain(check, Domain("number_or_range", low, high))


def choice(options: Sequence[Any]) -> Validator:
    def check(key: str, value: Any) -> Any:
        try:
            known = value in options
        except TypeError:  # an unhashable value compared against a set or dict keys
            known = False
        if not known:
            _fail(key, value, f"one of {list(options)}")
        return value

    return with_domain(check, Domain("choice", options=tuple(options)))


def optional(inner: Validator) -> Validator:
    def check(key: str, value: Any) -> Any:
        return None if value is None else inner(key, value)

    return with_domain(check, Domain("optional", inner=domain_of(inner)))


def fields(name: str, bounds: Mapping[str, Validator]) -> Validator:
    """None or a dict overriding some numeric fields of the parameter set `name`, each
    checked by its own validator (its physical range)."""

    def check(key: str, value: Any) -> Any:
        if value is None:
            return None
        if not isinstance(value, Mapping):
            _fail(key, value, f"None or a dict of {name} fields")
        for field, field_value in value.items():
            if field not in bounds:
                raise ValueError(f"{key} field {field!r} is unknown; allowed: {sorted(bounds)}")
            bounds[field](f"{key}[{field!r}]", field_value)
        return dict(value)

    domain = Domain("fields", fields=tuple((f, domain_of(v)) for f, v in bounds.items()))
    return with_domain(check, domain)


def check_memory(env_name: str, keys: Sequence[str], row_bytes: float, num_envs: int) -> None:
    """Refuse a keyword-sized buffer before it is allocated: above ROW_MEMORY_LIMIT for one
    sub-env, or above half the machine's memory for the batch, naming the keys that size it."""
    names = ", ".join(keys)
    if row_bytes > ROW_MEMORY_LIMIT:
        raise ValueError(
            f"{env_name}: {names} would need {row_bytes / 2**30:.3g} GiB per sub-env "
            f"(limit {ROW_MEMORY_LIMIT / 2**30:.3g} GiB): reduce them"
        )
    total, available = row_bytes * num_envs, 0.5 * physical_memory()
    if total > available:
        raise ValueError(
            f"{env_name}: {names} with num_envs={num_envs} would need {total / 2**30:.3g} GiB, "
            f"more than half this machine's memory ({available / 2**30:.3g} GiB): reduce them or num_envs"
        )


def physical_memory() -> float:
    """Bytes of physical memory (sysconf; 16 GiB where the platform does not say)."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return float(16 << 30)


def speed_window(key: str, value: Any) -> Any:
    if value is None:
        return None
    if not (isinstance(value, (list, tuple)) and len(value) == 2 and all(is_finite_number(v) for v in value)):
        _fail(key, value, "None or a (v_low, v_high) pair in m/s")
    if not 0.0 <= value[0] < value[1] <= 100.0:
        _fail(key, value, "0 <= v_low < v_high <= 100 m/s")
    return (float(value[0]), float(value[1]))


with_domain(speed_window, Domain("examples", examples=(None, (10.0, 15.0), (0.0, 5.0))))


def interval_map(
    third: Callable[[str, Any, Any], Any], third_name: str, examples: tuple = (), span: float = 1000.0
) -> Validator:
    """None or a non-empty list of (x_start, x_end, X) road intervals, |x| ≤ span, with
    x_start < x_end and no two intervals overlapping; X is checked and converted by
    third(key, whole_value, X) (a surface, a μmax…)."""

    def check(key: str, value: Any) -> Any:
        if value is None:
            return None
        if not isinstance(value, (list, tuple)) or len(value) == 0:
            _fail(key, value, f"None or a non-empty list of (x_start, x_end, {third_name})")
        entries = []
        for entry in value:
            ok = isinstance(entry, (list, tuple)) and len(entry) == 3 and all(is_finite_number(x) for x in entry[:2])
            if not ok or not -span <= entry[0] < entry[1] <= span:
                _fail(key, value, f"entries (x_start, x_end, {third_name}) with -{span} <= x_start < x_end <= {span} m")
            entries.append((float(entry[0]), float(entry[1]), third(key, value, entry[2])))
        ordered = sorted(entries, key=lambda e: e[0])
        for first, second in zip(ordered, ordered[1:]):
            if second[0] < first[1]:
                _fail(key, value, f"intervals that do not overlap ({first[:2]} and {second[:2]} do)")
        return tuple(entries)

    return with_domain(check, Domain("examples", examples=(None, *examples)))


def _pair(inner: Validator) -> Validator:
    """A (front, rear) pair, each entry checked by `inner`."""

    def check(key: str, value: Any) -> Any:
        if not (isinstance(value, (list, tuple)) and len(value) == 2):
            _fail(key, value, "a (front, rear) pair")
        return tuple(inner(f"{key}[{i}]", v) for i, v in enumerate(value))

    return with_domain(check, Domain("pair", inner=domain_of(inner)))


def _driven(key: str, value: Any) -> Any:
    if not (isinstance(value, (list, tuple)) and len(value) == 2 and all(isinstance(v, bool) for v in value)):
        _fail(key, value, "(front, rear) booleans")
    if not any(value):
        _fail(key, value, "at least one driven axle")
    return tuple(value)


def _vehicle_field_validators() -> dict[str, Validator]:
    from envs.core.vehicles.presets import PAIR_FIELDS, VEHICLE_BOUNDS

    out: dict[str, Validator] = {}
    for name, (low, high) in VEHICLE_BOUNDS.items():
        out[name] = _pair(number(low, high)) if name in PAIR_FIELDS else number(low, high)
    out["driven"] = with_domain(_driven, Domain("examples", examples=((True, True), (True, False), (False, True))))
    return out


#: Defaults and validators of the car keywords every longitudinal env shares.
VEHICLE_DEFAULTS: dict[str, Any] = {"vehicle": "fpev2_kanon", "vehicle_params": None, "drive": None}
VEHICLE_VALIDATORS: dict[str, Validator] = {
    "vehicle": choice(("fpev2_kanon", "e_runner")),
    "vehicle_params": fields("VehicleParams", _vehicle_field_validators()),
    "drive": optional(choice(("4wd", "fwd", "rwd"))),
}


#: What `env.car` is in the envs with a car (Traction-v0, MinimumTime-v0, Cornering-v0).
CAR_DOC = "The car (VehicleParams): mass, geometry, motors, driven axles, λp0; public data, not privileged."


def build_vehicle(config: Mapping[str, Any]) -> Any:
    """The VehicleParams of a validated config: preset, field overrides, drive layout."""
    from envs.core.vehicles.presets import vehicle_from_config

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
    if not isinstance(scenario, str) or scenario not in scenarios:
        raise ValueError(f"{env_name}: scenario={scenario!r} is invalid: expected one of {sorted(scenarios)}")
    merged = {**defaults, **scenarios[scenario], **kwargs}
    resolved = {}
    for key, value in merged.items():
        try:
            resolved[key] = validators[key](key, value)
        except (ValueError, TypeError) as err:  # a TypeError from a wrong type still names the key
            message = str(err) if f"{key}" in str(err) else f"{key}={value!r} is invalid: {err}"
            raise ValueError(f"{env_name}: {message}") from None
    return resolved
