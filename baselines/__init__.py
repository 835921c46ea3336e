"""Hand-coded controllers from the studies and the literature, behind one batched protocol (`baselines.base`)."""

from __future__ import annotations

import importlib
from typing import Any

from baselines.bang_bang import BangBang, BangBangEstimated, BangBangTrueMap, BangBangUniform, RecedingHorizon
from baselines.base import Controller
from baselines.cornering import Conventional, LambdaMethodDYC
from baselines.cornering import LambdaMethod as CorneringLambdaMethod
from baselines.lq_preview import LQPreview
from baselines.slip_control import (
    FullThrottle,
    MaximumTransmissibleTorque,
    SlidingModeSlipControl,
    SlipRatioControl,
    SlipRatioControlOracle,
    SlipRatioExtremumSeeking,
)
from baselines.stick_slip import PID, Adaptive, AdaptiveNoPE, LuGreObserverCompensation
from baselines.suspension import (
    BumpPreview,
    Groundhook,
    Hybrid,
    Passive,
    PreviewSemiActive,
    Roughness,
    ShAdd,
    Skyhook,
)
from baselines.tire_workload import ExtremumSeekingPair, FixedSlip, LambdaMethod, OptimalPair

#: Baselines per env id: name → class built as cls(vector_env). A class may set
#: `env_overrides` (env keywords it needs, e.g. the prior map of a two-phase method: the
#: scoreboard then runs it on its own env with the same seeds) and `listed = False` (left out
#: of "all").
BASELINES: dict[str, dict[str, type]] = {
    "chassis/Traction-v0": {
        "full_throttle": FullThrottle,
        "src": SlipRatioControl,
        "src_oracle": SlipRatioControlOracle,
        "mtte": MaximumTransmissibleTorque,
        "src_extremum_seeking": SlipRatioExtremumSeeking,
        "src_sliding_mode": SlidingModeSlipControl,
    },
    "chassis/MinimumTime-v0": {
        "bang_bang_estimated": BangBangEstimated,
        "bang_bang_uniform": BangBangUniform,
        "bang_bang_true_map": BangBangTrueMap,
        "receding_horizon": RecedingHorizon,
        "bang_bang": BangBang,
    },
    "chassis/TireWorkload-v0": {
        "lambda_method": LambdaMethod,
        "fixed_slip": FixedSlip,
        "optimal_pair": OptimalPair,
        "extremum_seeking": ExtremumSeekingPair,
    },
    "chassis/StickSlip-v0": {
        "adaptive": Adaptive,
        "adaptive_no_pe": AdaptiveNoPE,
        "pid": PID,
        "lugre_observer": LuGreObserverCompensation,
    },
    "chassis/PreviewSuspension-v0": {
        "passive": Passive,
        "roughness": Roughness,
        "bump_preview": BumpPreview,
        "preview_semi_active": PreviewSemiActive,
        "skyhook": Skyhook,
        "sh_add": ShAdd,
        "groundhook": Groundhook,
        "hybrid": Hybrid,
        "lq_preview": LQPreview,
    },
    "chassis/Cornering-v0": {
        "lambda_method": CorneringLambdaMethod,
        "conventional": Conventional,
        "lambda_method_dyc": LambdaMethodDYC,
    },
}


def baseline_names(env_id: str, listed_only: bool = False) -> list[str]:
    table = BASELINES.get(env_id, {})
    return [name for name, cls in table.items() if getattr(cls, "listed", True) or not listed_only]


def _baseline_class(env_id: str, name: str) -> type:
    table = BASELINES.get(env_id, {})
    if name not in table:
        raise ValueError(f"unknown controller {name!r} for {env_id}; choose from {sorted(table)}")
    return table[name]


#: The action mode the baselines act in per env with an `action_mode` keyword, and what it commands: the
#: longitudinal envs' motor torques (envs.car), PreviewSuspension-v0's valve current, Cornering-v0's wheel torques
#: and steering, StickSlip-v0's actuator force, TireWorkload-v0's wheel torque and steering rate.
NATIVE_ACTION_MODES: dict[str, tuple[str, str]] = {
    "chassis/Traction-v0": ("torque", "motor torques"),
    "chassis/MinimumTime-v0": ("torque", "motor torques"),
    "chassis/PreviewSuspension-v0": ("current", "valve currents"),
    "chassis/Cornering-v0": ("torque", "wheel torques and steering"),
    "chassis/StickSlip-v0": ("force", "the actuator force"),
    "chassis/TireWorkload-v0": ("torque", "the wheel torque and steering rate"),
}


def make_baseline(env_id: str, name: str, vector_env: Any) -> Controller:
    """Build baseline `name` for `env_id`; ValueError naming the choices if unknown, or if the env
    was built in another action mode than the one the baselines command (`NATIVE_ACTION_MODES`)."""
    cls = _baseline_class(env_id, name)
    config = getattr(getattr(vector_env, "unwrapped", vector_env), "config", None) or {}
    if env_id in NATIVE_ACTION_MODES and "action_mode" in config:
        native, acts_on = NATIVE_ACTION_MODES[env_id]
        if config["action_mode"] != native:
            raise ValueError(
                f"baseline {name!r} acts on {acts_on}: build the env with action_mode={native!r} "
                f"(this {env_id} has action_mode={config['action_mode']!r})"
            )
    return cls(vector_env)


def baseline_env_overrides(env_id: str, name: str) -> dict[str, Any]:
    """Env keywords baseline `name` runs with (empty for most)."""
    return dict(getattr(_baseline_class(env_id, name), "env_overrides", {}))


def baseline_env_requires(env_id: str, name: str) -> dict[str, Any]:
    """Env keywords baseline `name` must run with whatever the scoring env sets: the native action
    mode (`NATIVE_ACTION_MODES`) where the env has an `action_mode` keyword, with the keywords only another
    mode takes at their defaults (the module's `NATIVE_MODE_DEFAULTS`, e.g. MinimumTime-v0's
    `slip_control_frequency`, which a torque-mode env refuses). A scoreboard applies them
    only where its keywords set another value (`agents.scoreboard.run_scoreboard`), so a default one is
    unchanged. ValueError for an env with an `action_mode` keyword but no native mode listed: a
    baseline would otherwise run in whatever mode the scoring keywords set."""
    _baseline_class(env_id, name)
    from envs import ENVIRONMENTS

    if env_id not in ENVIRONMENTS:
        return {}
    module = importlib.import_module(ENVIRONMENTS[env_id][0].split(":")[0])
    if "action_mode" not in module.VALIDATORS:
        return {}
    if env_id not in NATIVE_ACTION_MODES:
        raise ValueError(f"{env_id} has an action_mode keyword but no native baseline mode in NATIVE_ACTION_MODES")
    return {"action_mode": NATIVE_ACTION_MODES[env_id][0], **getattr(module, "NATIVE_MODE_DEFAULTS", {})}
