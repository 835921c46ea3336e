"""Minimum-time straight-line maneuver with an ideal force limit (docs/design.md#minimum-time, Fuse-thesis §4).

    min t_f  s.t.  |F_all| ≤ F_lim = μmax(X) M g (1 + K_DF V²),  M V̇ = F_all − F_DR(V),  Ẋ = V,
    from (X0, V0) to (Xf, Vf).

The optimum is bang-bang: full traction until the state meets the braking-limit curve V_lim(X),
obtained by integrating full braking backwards from (Xf, Vf), then full braking. Both arcs are
integrated in space on a common grid (batched over environments, pure functions):

    d(V²)/dX = 2 a(V, X)                         (no singularity at V = 0)
    Δt = 2 ΔX / (V_k + V_{k+1})                   (exact for piecewise-constant acceleration)

with the acceleration of full traction a = (F_lim − F_DR)/M and of full braking
a = −[(μmax M g + a_DR) + b V + (μmax M g K_DF + c) V²]/M. The grid step (default 5 mm) makes
the times accurate to well under 0.1 % on the thesis' maps (tests/test_minimum_time.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs.core.constants import GRAVITY
from envs.core.roads.surfaces import MU_MAX, RoadBatch, surface_at
from envs.core.vehicles.longitudinal import VehicleArrays, driving_resistance
from envs.core.vehicles.presets import VehicleParams


@dataclass(frozen=True)
class BangBangPlan:
    """Result of the bang-bang optimisation per environment (arrays of shape (N,))."""

    t_switch: np.ndarray  # time of the switch from traction to braking [s]
    x_switch: np.ndarray  # position of the switch [m]
    v_switch: np.ndarray  # speed at the switch [m/s]
    t_final: np.ndarray  # arrival time at x_final [s]
    feasible: np.ndarray  # False where the start already lies above the braking-limit curve
    # On the plan's grid (N, G), x_initial to x_final: the maneuver's time at each point (traction arc
    # before the switch, braking arc after) and the braking-limit curve V_lim(X). Kept because they cost
    # nothing more (the integration makes them), so a caller needing the time along the optimum (a
    # reward potential) does not integrate twice.
    t_path: np.ndarray
    v_limit: np.ndarray


def _grid(
    x_initial: np.ndarray, x_final: np.ndarray, step: float, n_points: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Positions (N, G) from x_initial to x_final with G shared points, and each row's ΔX
    (G from the longest row at `step` unless given)."""
    if n_points is None:
        n_points = int(np.ceil(np.max(x_final - x_initial) / step)) + 1
    fraction = np.linspace(0.0, 1.0, n_points)
    positions = x_initial[:, None] + (x_final - x_initial)[:, None] * fraction
    return positions, (x_final - x_initial) / (n_points - 1)


def _accelerations(speed: np.ndarray, mu_max: np.ndarray, v: VehicleArrays) -> tuple[np.ndarray, np.ndarray]:
    """(full-traction, full-braking) accelerations at speed V ≥ 0 on friction μmax."""
    grip = mu_max * v.mass * GRAVITY * (1.0 + v.downforce_coeff * speed * speed)
    resistance = driving_resistance(speed, v.drag)  # eq. 3-5 (V ≥ 0 here)
    return (grip - resistance) / v.mass, -(grip + resistance) / v.mass


def _integrate(
    dx: np.ndarray,
    mu: np.ndarray,
    v0: np.ndarray,
    v: VehicleArrays,
    braking: bool,
    backward: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """Speeds and times along the uniform grid of spacing dx (N,) on which μmax is sampled (N, G),
    under full traction or full braking, from the first point forward or from the last point
    backward (times then count to the end).

    Heun's method on E = V²; μ is held at the value of the interval's start (as the map is
    piecewise constant, a patch edge costs at most one grid step of error).
    """
    n_points = mu.shape[1]
    energy = np.zeros(mu.shape)
    times = np.zeros(mu.shape)
    start = n_points - 1 if backward else 0
    energy[:, start] = v0 * v0
    sign = -1.0 if backward else 1.0  # d(V²)/d(−X) = −2a when integrating backwards
    pick = 1 if braking else 0
    for k in range(n_points - 1, 0, -1) if backward else range(n_points - 1):  # space grid, not envs
        nxt = k - 1 if backward else k + 1
        cell_mu = mu[:, min(k, nxt)]
        e0 = energy[:, k]
        a0 = _accelerations(np.sqrt(np.maximum(e0, 0.0)), cell_mu, v)[pick]
        e_trial = np.maximum(e0 + sign * 2.0 * a0 * dx, 0.0)
        a1 = _accelerations(np.sqrt(e_trial), cell_mu, v)[pick]
        energy[:, nxt] = np.maximum(e0 + sign * dx * (a0 + a1), 0.0)
        v_a, v_b = np.sqrt(e0), np.sqrt(energy[:, nxt])
        times[:, nxt] = times[:, k] + 2.0 * dx / np.maximum(v_a + v_b, 1e-9)
    return np.sqrt(energy), times


def friction_on_grid(road: RoadBatch, positions: np.ndarray) -> np.ndarray:
    """μmax(X) of each environment's map at the grid positions (N, G)."""
    return surface_at(road, positions)[..., MU_MAX]


def braking_limit_curve(
    road: RoadBatch,
    vehicle: VehicleParams,
    x_initial: np.ndarray,
    x_final: np.ndarray,
    v_final: np.ndarray,
    n_points: int,
) -> tuple[np.ndarray, np.ndarray]:
    """V_lim(X) on the map `road`: the highest speed at X from which full braking still reaches
    (x_final, v_final) (integrated backwards). Returns positions and V_lim, both (N, n_points)."""
    positions, dx = _grid(x_initial, x_final, 0.0, n_points)
    return positions, braking_limit_on_grid(friction_on_grid(road, positions), dx, v_final, vehicle)


def braking_limit_on_grid(mu: np.ndarray, dx: np.ndarray, v_final: np.ndarray, vehicle: VehicleParams) -> np.ndarray:
    """V_lim on a uniform grid (N, G) of spacing dx (N,) whose last point is the target, with
    μmax already sampled on it (N, G): `braking_limit_curve` for a map held as grid values,
    e.g. one updated online by a controller (baselines.bang_bang.RecedingHorizon)."""
    v = VehicleArrays.from_params(vehicle)
    return _integrate(dx, mu, v_final, v, braking=True, backward=True)[0]


def bang_bang_plan(
    road: RoadBatch,
    vehicle: VehicleParams,
    x_initial: np.ndarray,
    v_initial: np.ndarray,
    x_final: np.ndarray,
    v_final: np.ndarray,
    step: float = 0.005,
    n_points: int | None = None,
) -> BangBangPlan:
    """Optimal bang-bang maneuver on `road` (the map the planner believes), batched.

    The grid has `n_points` per row (default: the longest row at `step`); fixing it makes
    each row's result independent of the other rows in the batch."""
    v = VehicleArrays.from_params(vehicle)
    positions, dx = _grid(x_initial, x_final, step, n_points)
    mu = friction_on_grid(road, positions)
    v_traction, t_traction = _integrate(dx, mu, v_initial, v, braking=False, backward=False)
    v_limit, t_to_go = _integrate(dx, mu, v_final, v, braking=True, backward=True)
    gap = v_traction - v_limit
    feasible = gap[:, 0] <= 1e-9
    crossed = gap >= 0.0
    crossed[:, -1] = True
    k = np.argmax(crossed[:, 1:], axis=1) + 1  # first grid point at or past the switch
    rows = np.arange(len(k))
    # Linear interpolation of the crossing inside [k−1, k].
    g0, g1 = gap[rows, k - 1], gap[rows, k]
    w = np.clip(-g0 / np.where(g1 - g0 > 0, g1 - g0, 1.0), 0.0, 1.0)

    def lerp(values: np.ndarray) -> np.ndarray:
        return values[rows, k - 1] + w * (values[rows, k] - values[rows, k - 1])

    t_switch = lerp(t_traction)
    x_switch = lerp(positions)
    t_final = t_switch + lerp(t_to_go)
    return BangBangPlan(
        t_switch=t_switch,
        x_switch=x_switch,
        v_switch=lerp(v_traction),
        t_final=t_final,
        feasible=feasible,
        t_path=np.where(positions <= x_switch[:, None], t_traction, t_final[:, None] - t_to_go),
        v_limit=v_limit,
    )


def arrival_speed(
    road: RoadBatch,
    vehicle: VehicleParams,
    x_initial: np.ndarray,
    v_initial: np.ndarray,
    x_switch: np.ndarray,
    x_final: np.ndarray,
    step: float = 0.005,
) -> np.ndarray:
    """Speed at x_final when a plan's switch point is flown on the true `road`:
    full traction up to x_switch, then full braking (ideal force limit)."""
    v = VehicleArrays.from_params(vehicle)
    positions, dx = _grid(x_initial, x_switch, step)
    mu = friction_on_grid(road, positions)
    v_switch = _integrate(dx, mu, v_initial, v, braking=False, backward=False)[0][:, -1]
    positions, dx = _grid(x_switch, x_final, step)
    mu = friction_on_grid(road, positions)
    return _integrate(dx, mu, v_switch, v, braking=True, backward=False)[0][:, -1]
