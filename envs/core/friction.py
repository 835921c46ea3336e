"""Stick-slip friction: LuGre, Karnopp and the Stribeck curve, and the 1-DOF plant they act on
(DESIGN §2.5, Jeon-2000 eqs. 2–6 and 33–35, Table 1).

Plant: m ẍ + F + e_d = u (u the actuator force, e_d a disturbance).

LuGre (eqs. 33–35): ż = v − σ0 |v| z / g(v), F = σ0 z + σ1 ż + σ2 v,
g(v) = F_c + (F_s − F_c) exp(−(v/v_s)²). At constant v the bristle state settles at
z = sgn(v) g(v)/σ0 and F = g(v) sgn(v) + σ2 v (the Stribeck curve, `stribeck_force`).

Integration. The bristle equation is stiff: its rate σ0|v|/g(v) reaches 6e5 1/s at 6 m/s, so
explicit schemes need dt ≤ 3e-6 s. With v held over a substep it is linear in z, so z is
advanced exactly: z' = z e^(−a dt) + v (1 − e^(−a dt))/a, a = σ0|v|/g(v) (→ z + v dt as
a → 0). The friction force over the substep uses the exact mean of ż and the trapezoidal
mean of z; the velocity is then updated semi-implicitly in the friction's viscous part
(σ1 + σ2, the presliding damping): accurate at 1e-4 s (tests/test_friction.py).

Karnopp (eqs. 2–6): F = F_slip μ(v) + F_stick (1 − μ(v)), μ(v) = 1 if |v| > D_v else 0,
F_stick = sgn(u) min(|u|, F_s), F_slip = F_c sgn(v) + F_v v. Inside the stick band a net
force below F_s holds the mass: its velocity is set to 0 (the model's zero acceleration
would otherwise let a mass inside the band drift at up to D_v).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LuGreParams:
    """LuGre friction, Jeon-2000 Table 1: σ0 [N/m], σ1 [N s/m], σ2 [N s/m], F_c, F_s [N], v_s [m/s]."""

    sigma0: float = 1e5
    sigma1: float = float(np.sqrt(1e5))
    sigma2: float = 0.4
    coulomb: float = 1.0
    static: float = 1.5
    stribeck_velocity: float = 0.001


@dataclass(frozen=True)
class KarnoppParams:
    """Karnopp friction (eqs. 2–6); defaults are the controller's Table 2 initial estimates'
    true counterparts of Table 1 (F_s 1.5 N, F_c 1 N, F_v = σ2 0.4 N s/m) and D_v 0.000855 m/s."""

    coulomb: float = 1.0
    static: float = 1.5
    viscous: float = 0.4
    stick_velocity: float = 0.000855


@dataclass
class PlantState:
    """Mutable batch state (N,) arrays: position x [m], velocity v [m/s], bristle state z [m]."""

    position: np.ndarray
    velocity: np.ndarray
    bristle: np.ndarray

    @classmethod
    def zeros(cls, num_envs: int) -> "PlantState":
        return cls(np.zeros(num_envs), np.zeros(num_envs), np.zeros(num_envs))


def stribeck_curve(velocity: np.ndarray, p: LuGreParams) -> np.ndarray:
    """g(v) = F_c + (F_s − F_c) exp(−(v/v_s)²) (eq. 35)."""
    ratio = velocity / p.stribeck_velocity
    return p.coulomb + (p.static - p.coulomb) * np.exp(-ratio * ratio)


def stribeck_force(velocity: np.ndarray, p: LuGreParams) -> np.ndarray:
    """Steady-state LuGre friction at constant velocity: g(v) sgn(v) + σ2 v."""
    return stribeck_curve(velocity, p) * np.sign(velocity) + p.sigma2 * velocity


def lugre_step(state: PlantState, force: np.ndarray, mass: np.ndarray, p: LuGreParams, dt: float) -> np.ndarray:
    """Advance the plant one substep under the net applied force u − e_d (N,), in place.

    Returns the mean LuGre friction force over the substep [N].
    """
    v = state.velocity
    rate = p.sigma0 * np.abs(v) / stribeck_curve(v, p)
    decay = np.exp(-rate * dt)
    # (1 − e^(−a dt))/a, continuous at a = 0 where it is dt.
    gain = np.where(rate * dt > 1e-12, -np.expm1(-rate * dt) / np.maximum(rate, 1e-300), dt)
    bristle_new = state.bristle * decay + v * gain
    bristle_rate = (bristle_new - state.bristle) / dt
    # Friction without its viscous part, then the velocity implicit in σ1 + σ2: the ż of the
    # exact update already contains v, so only the σ2 v term and the σ1 share in v are moved.
    elastic = p.sigma0 * 0.5 * (state.bristle + bristle_new) + p.sigma1 * (bristle_rate - v * gain / dt)
    damping = p.sigma1 * gain / dt + p.sigma2
    velocity_new = (mass * v + dt * (force - elastic)) / (mass + dt * damping)
    friction = elastic + damping * velocity_new
    state.position = state.position + 0.5 * dt * (v + velocity_new)
    state.velocity = velocity_new
    state.bristle = bristle_new
    return friction


def karnopp_friction(velocity: np.ndarray, force: np.ndarray, p: KarnoppParams) -> tuple[np.ndarray, np.ndarray]:
    """(friction force, stuck mask) of the Karnopp model for net applied force u − e_d."""
    stuck = np.abs(velocity) <= p.stick_velocity
    stick = np.sign(force) * np.minimum(np.abs(force), p.static)
    slip = p.coulomb * np.sign(velocity) + p.viscous * velocity
    return np.where(stuck, stick, slip), stuck & (np.abs(force) <= p.static)


def karnopp_step(state: PlantState, force: np.ndarray, mass: np.ndarray, p: KarnoppParams, dt: float) -> np.ndarray:
    """Advance the plant one substep with Karnopp friction, in place; returns the friction."""
    friction, held = karnopp_friction(state.velocity, force, p)
    velocity_new = np.where(held, 0.0, state.velocity + dt * (force - friction) / mass)
    state.position = state.position + 0.5 * dt * (state.velocity + velocity_new)
    state.velocity = velocity_new
    return friction
