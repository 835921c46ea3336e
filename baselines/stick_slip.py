"""Positioning controllers for the stick-slip plant (Jeon-2000, docs/design.md#friction-compensation): the paper's
adaptive friction compensation, its ablation without the nonlinear term, and a PID. The
batched laws themselves (eqs. 11–21 and the PID rule) are `envs.core.control.friction_compensation`;
this module turns the StickSlip-v0 observation into their physical signals.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from envs.core.control.friction_compensation import AdaptiveGains, AdaptiveLaw, PIDLaw


class _PositioningController:
    """Env-facing wrapper: decodes the StickSlip-v0 observation into physical signals, runs a
    batched law, returns the force as a fraction of the env's force limit."""

    name = ""
    privileged = False

    def __init__(self, env: Any, law: Any):
        self.law = law
        self.dt = env.dt
        self.force_limit = env.config["force_limit"]
        self.observation = env.observation_layout

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.law.reset(num_envs)

    def episode_done(self, done: np.ndarray) -> None:
        self.law.clear(done)

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        measured = self.observation.decode(obs)
        force = self.law.control(
            measured["error"],
            measured["error_rate"],
            measured["reference_accel"],
            measured["velocity"],
            self.dt,
        )
        return np.clip(force / self.force_limit, -1.0, 1.0)[:, None]


class Adaptive(_PositioningController):
    """The paper's adaptive friction compensation (eqs. 11–21), gains eq. 37, Table 2 starts.
    At each episode's end it reports its estimates (`estimate_mass`, `estimate_kd`,
    `estimate_static`, `estimate_coulomb`, `estimate_viscous`) as episode metrics."""

    name = "adaptive"

    def __init__(self, env: Any, gains: AdaptiveGains = AdaptiveGains()):
        super().__init__(env, AdaptiveLaw(gains))

    def episode_metrics(self, done: np.ndarray) -> dict[str, np.ndarray]:
        return {f"estimate_{key}": value.copy() for key, value in self.law.estimates.items()}


class AdaptiveNoPE(Adaptive):
    """The same without the nonlinear term k_d P(E) (the paper's ablation)."""

    name = "adaptive_no_pe"

    def __init__(self, env: Any, gains: AdaptiveGains = AdaptiveGains()):
        _PositioningController.__init__(self, env, AdaptiveLaw(gains, nonlinear_term=False))


class PID(_PositioningController):
    """PID with acceleration feed-forward, tuned by the rule in the module docstring."""

    name = "pid"

    def __init__(self, env: Any, gains: AdaptiveGains = AdaptiveGains(), integral_ratio: float = 0.1):
        super().__init__(env, PIDLaw(gains, integral_ratio))
