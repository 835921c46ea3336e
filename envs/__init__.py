"""chassis-gym environments. Importing this package registers them with Gymnasium.

Registration is idempotent, so the package can be imported in spawned subprocesses and
`gym.make("envs:chassis/Traction-v0")` works.
"""

import importlib
from typing import Any

from gymnasium.envs.registration import register, registry

ENVIRONMENTS = {
    "chassis/Traction-v0": ("envs.traction:TractionEnv", "envs.traction:TractionVectorEnv"),
    "chassis/MinimumTime-v0": ("envs.minimum_time:MinimumTimeEnv", "envs.minimum_time:MinimumTimeVectorEnv"),
    "chassis/TireWorkload-v0": ("envs.tire_workload:TireWorkloadEnv", "envs.tire_workload:TireWorkloadVectorEnv"),
    "chassis/StickSlip-v0": ("envs.stick_slip:StickSlipEnv", "envs.stick_slip:StickSlipVectorEnv"),
    "chassis/PreviewSuspension-v0": (
        "envs.preview_suspension:PreviewSuspensionEnv",
        "envs.preview_suspension:PreviewSuspensionVectorEnv",
    ),
    "chassis/Cornering-v0": ("envs.cornering:CorneringEnv", "envs.cornering:CorneringVectorEnv"),
}

for _env_id, (_entry, _vector_entry) in ENVIRONMENTS.items():
    if _env_id not in registry:
        register(id=_env_id, entry_point=_entry, vector_entry_point=_vector_entry, disable_env_checker=False)


def _module(env_id: str) -> Any:
    return importlib.import_module(ENVIRONMENTS[env_id][0].split(":")[0])


def observation_keywords(env_id: str) -> tuple[str, ...]:
    """Keywords of `env_id` that shape its observation (the module's `OBSERVATION` layout) or its action
    space (`ACTION_KEYWORDS`): an agent is scored on an env built with the values it was trained with."""
    if env_id not in ENVIRONMENTS:
        return ()
    module = _module(env_id)
    keys = (*module.OBSERVATION.keywords, *getattr(module, "ACTION_KEYWORDS", ()))
    return tuple(dict.fromkeys(keys))


def observation_overrides(env_id: str, trained_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The values of the observation keywords an env built with `trained_kwargs` resolves to,
    including those its scenario sets (e.g. Traction-v0's `tab15` car): what an agent trained
    with `trained_kwargs` must be scored with. ValueError if `trained_kwargs` are invalid."""
    keys = observation_keywords(env_id)
    if not keys:
        return {}
    config = _module(env_id).make_config(dict(trained_kwargs))
    return {key: config[key] for key in keys}
