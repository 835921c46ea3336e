"""Hand-coded controllers from the studies, behind one batched protocol (`baselines.base`)."""

from __future__ import annotations

from typing import Any, Callable

from baselines.base import Controller
from baselines.slip_control import FullThrottle, SlipRatioControl, SlipRatioControlOracle

#: Baselines per env id: name → factory(vector_env) -> Controller.
BASELINES: dict[str, dict[str, Callable[[Any], Controller]]] = {
    "chassis/Traction-v0": {
        "full_throttle": FullThrottle,
        "src": SlipRatioControl,
        "src_oracle": SlipRatioControlOracle,
    },
}


def baseline_names(env_id: str) -> list[str]:
    return list(BASELINES.get(env_id, {}))


def make_baseline(env_id: str, name: str, vector_env: Any) -> Controller:
    """Build baseline `name` for `env_id`; ValueError naming the choices if unknown."""
    table = BASELINES.get(env_id, {})
    if name not in table:
        raise ValueError(f"unknown controller {name!r} for {env_id}; choose from {sorted(table)}")
    return table[name](vector_env)
