"""Combined-slip tire forces and the λ-Method (docs/design.md#combined-slip, Fuse-thesis §2.2.3 and chapter 5).

A tire running at slip ratio λ (eq. 2-15, on the speed magnitudes |V_w|, |V|) and slip angle α
gives a force (F_x, F_y) in the wheel frame: x along the wheel heading, y to its left. Forces
are returned as friction coefficients f = F/N, so a force's workload is η = |f|/μmax
(eq. 2-19) and its direction θ = atan2(f_y, f_x): θ = 0 pure traction, 90° pure lateral,
180° pure braking. α > 0 means the wheel heading is turned counter-clockwise from its
velocity, which gives f_y > 0.

Three tire truths, each a pure batched function of (λ, α) and per-row parameters:

- `lambda_method_forces`: the thesis' own model (eqs. 2-15..2-19). With K = |V_w|/|V| the
  slip velocity V⃗_w − V⃗ has length A·|V|, A = sqrt((K sin α)² + (1 − K cos α)²); the
  combined slip is |λ| = A/K (K ≥ 1) or A (K < 1) and the force μ(|λ|)·N points along
  V⃗_w − V⃗. μ(·) is the Magic Formula with its peak μmax at λp0 (C = 1.65, E = 0).
- `brush_forces`: the brush model (eqs. 2-20..2-31) with stiffness ratio φ = C_y/C_x and
  K_b = 1/λp0 (pure traction saturates at λp0; the [assumed] reading of eq. 2-27).
  As in the thesis, its slip variable is the same λ as the λ-Method's.
- `magic_formula_forces`: a combined-slip Magic Formula with PAC2002 weighting functions
  G_xα, G_yκ (Pacejka, Tire and Vehicle Dynamics §4.3.2) on pure curves μmax·sin(C atan(Bx))
  with the longitudinal peak at λp0 and the lateral curve the longitudinal one with slip
  stiffness φ·B in tan α ([assumed], the brush model's C_y = φ C_x). The weighting
  coefficients are the combined-slip set of the CommonRoad vehicle models (vehicle 2);
  the camber and asymmetry shifts are left out, so the tire is symmetric in α. Like the
  brush model here it is evaluated at the thesis' λ where PAC2002 has κ (κ = λ/(1 − λ) when
  driving; the two agree to first order) [assumed].

`optimal_slip_pair` is the λ-Method's closed-form (λ, α) for a force direction θ (eqs.
5-1..5-9) and `lambda_method_slip_for_angle` its slip ratio for a given slip angle (the
variable slip ratio of the cornering experiments). `best_slip_pair` and `best_slip_for_angle`
search any model numerically: the per-model optimum the environment scores against.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from envs.core.batch import BatchState, batch_field
from envs.core.tires.curves import MF_SHAPE, magic_formula, magic_formula_stiffness

TIRE_MODELS = ("lambda_method", "brush", "magic_formula")
#: Slip ratio floor near a locked wheel, where the brush model divides by 1 + λ.
LOCKED_MARGIN = 1e-6


@dataclass(frozen=True)
class TireParams(BatchState):
    """Per-row tire and surface parameters, arrays broadcastable against the slips: (N,) per
    tire, or (N, wheels) per wheel of a car; `take(index)` gives rows `index` (a copy).

    mu_max: peak friction μmax; lambda_p0: slip ratio of the pure longitudinal peak;
    phi: stiffness ratio φ = C_y/C_x (brush and Magic Formula; the λ-Method model has none).
    """

    mu_max: np.ndarray = batch_field()
    lambda_p0: np.ndarray = batch_field()
    phi: np.ndarray = batch_field()

    def column(self) -> "TireParams":
        """The parameters as (N, 1) columns, to broadcast against (N, G) grids of slips."""
        return TireParams(self.mu_max[:, None], self.lambda_p0[:, None], self.phi[:, None])


@dataclass(frozen=True)
class CombinedSlipCoefficients:
    """PAC2002 combined-slip weighting coefficients (CommonRoad vehicle 2, shifts omitted)."""

    r_bx1: float = 13.276
    r_bx2: float = -13.778
    r_cx1: float = 1.2568
    r_ex1: float = 0.6522
    r_by1: float = 7.1433
    r_by2: float = 9.1916
    r_cy1: float = 1.0719
    r_ey1: float = -0.2757


PAC2002 = CombinedSlipCoefficients()


def _slip_velocity(slip: np.ndarray, slip_angle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """V⃗_w − V⃗ in the wheel frame per unit of the larger speed; its length is the combined slip.

    Driving (λ ≥ 0, K = 1/(1 − λ)): (V⃗_w − V⃗)/|V_w| = (1 − (1 − λ) cos α, (1 − λ) sin α), of
    length A/K; braking (K = 1 + λ): (V⃗_w − V⃗)/|V| = (1 + λ − cos α, sin α), of length A
    (eqs. 2-16..2-18). Written this way no branch divides by zero.
    """
    driving = slip >= 0.0
    cos_a = np.cos(slip_angle)
    scale = np.where(driving, 1.0 - slip, 1.0)
    return np.where(driving, 1.0 - scale * cos_a, 1.0 + slip - cos_a), scale * np.sin(slip_angle)


def combined_slip_magnitude(slip: np.ndarray, slip_angle: np.ndarray) -> np.ndarray:
    """The λ-Method's combined slip |λ| = A/K (K ≥ 1) or A (K < 1) (eqs. 2-16..2-18)."""
    return np.hypot(*_slip_velocity(slip, slip_angle))


def lambda_method_forces(slip: np.ndarray, slip_angle: np.ndarray, tire: TireParams) -> tuple[np.ndarray, np.ndarray]:
    """(f_x, f_y) of the λ-Method tire model: μ(|λ|) along V⃗_w − V⃗ (eqs. 2-15..2-19)."""
    dx, dy = _slip_velocity(slip, slip_angle)
    combined = np.maximum(np.hypot(dx, dy), 1e-12)
    mu, _ = magic_formula(combined, tire.mu_max, magic_formula_stiffness(tire.lambda_p0), MF_SHAPE, 0.0)
    ratio = mu / combined  # finite at zero slip: the curve's initial slope
    return ratio * dx, ratio * dy


def brush_forces(slip: np.ndarray, slip_angle: np.ndarray, tire: TireParams) -> tuple[np.ndarray, np.ndarray]:
    """(f_x, f_y) of the brush model (eqs. 2-20..2-31), K_b = 1/λp0.

    Driving: tan θ_b = φ(1 − λ) tan α / λ, s = K_b sqrt(λ² + φ²(1 − λ)² tan² α);
    braking: tan θ_b = φ tan α / λ, s = K_b sqrt(λ² + φ² tan² α) / (1 + λ);
    |f| = μmax (3s − 3s² + s³) for s < 1, μmax for s ≥ 1 (full sliding).
    """
    driving = slip >= 0.0
    lateral = tire.phi * np.tan(slip_angle) * np.where(driving, 1.0 - slip, 1.0)
    gain = np.where(driving, 1.0, 1.0 / np.maximum(1.0 + slip, LOCKED_MARGIN)) / tire.lambda_p0
    length = np.hypot(slip, lateral)
    s = gain * length
    # |f|/s written without dividing by s: 3 − 3s + s² below saturation, 1/s beyond it.
    per_s = np.where(s < 1.0, 3.0 - 3.0 * s + s * s, 1.0 / np.maximum(s, 1.0))
    ratio = tire.mu_max * per_s * gain
    return ratio * slip, ratio * lateral


def _weighting(stiffness: np.ndarray, slip: np.ndarray, shape: float, curvature: float) -> np.ndarray:
    """PAC2002 weighting cos(C atan(Bx − E(Bx − atan Bx))), floored at 0."""
    bx = stiffness * slip
    return np.maximum(np.cos(shape * np.arctan(bx - curvature * (bx - np.arctan(bx)))), 0.0)


def magic_formula_forces(
    slip: np.ndarray, slip_angle: np.ndarray, tire: TireParams, coeffs: CombinedSlipCoefficients = PAC2002
) -> tuple[np.ndarray, np.ndarray]:
    """(f_x, f_y) of the combined-slip Magic Formula: f_x = f_x0(λ) G_xα, f_y = f_y0(α) G_yκ.

    f_x0 = μmax sin(C atan(B λ)), f_y0 = μmax sin(C atan(φ B tan α)), B = tan(π/2C)/λp0;
    G_xα weights tan α with B_xα = r_bx1 cos(atan(r_bx2 λ)), G_yκ weights λ with
    B_yκ = r_by1 cos(atan(r_by2 tan α)) (PAC2002 without shifts).
    """
    tan_a = np.tan(slip_angle)
    b = magic_formula_stiffness(tire.lambda_p0)
    fx0, _ = magic_formula(slip, tire.mu_max, b, MF_SHAPE, 0.0)
    fy0, _ = magic_formula(tan_a, tire.mu_max, tire.phi * b, MF_SHAPE, 0.0)
    g_xa = _weighting(coeffs.r_bx1 * np.cos(np.arctan(coeffs.r_bx2 * slip)), tan_a, coeffs.r_cx1, coeffs.r_ex1)
    g_yk = _weighting(coeffs.r_by1 * np.cos(np.arctan(coeffs.r_by2 * tan_a)), slip, coeffs.r_cy1, coeffs.r_ey1)
    fx, fy = fx0 * g_xa, fy0 * g_yk
    # The weights alone let the resultant exceed μmax in combined slip with these pure
    # curves (by up to 4.7 % at φ = 0.8, 14 % at φ = 2); Coulomb's limit caps it on the
    # friction circle.
    cap = np.minimum(1.0, tire.mu_max / np.maximum(np.hypot(fx, fy), 1e-12))
    return fx * cap, fy * cap


FORCE_MODELS: dict[str, Callable[[np.ndarray, np.ndarray, TireParams], tuple[np.ndarray, np.ndarray]]] = {
    "lambda_method": lambda_method_forces,
    "brush": brush_forces,
    "magic_formula": magic_formula_forces,
}


def tire_forces(
    model: str, slip: np.ndarray, slip_angle: np.ndarray, tire: TireParams
) -> tuple[np.ndarray, np.ndarray]:
    """(f_x, f_y) = (F_x, F_y)/N of tire model `model` (one of TIRE_MODELS)."""
    return FORCE_MODELS[model](slip, slip_angle, tire)


#: Half step of the central difference ∂f_x/∂λ (the force functions are smooth to ~1e-12).
SLOPE_STEP = 1e-6


def longitudinal_slope(model: str, slip: np.ndarray, slip_angle: np.ndarray, tire: TireParams) -> np.ndarray:
    """max(∂f_x/∂λ, 0) by central differences: the stabilising slope the semi-implicit wheel
    update linearises the tire force with (`envs.core.tires.wheel.implicit_wheel_change`)."""
    ahead, _ = tire_forces(model, slip + SLOPE_STEP, slip_angle, tire)
    behind, _ = tire_forces(model, slip - SLOPE_STEP, slip_angle, tire)
    return np.maximum((ahead - behind) / (2.0 * SLOPE_STEP), 0.0)


def workload(fx: np.ndarray, fy: np.ndarray, mu_max: np.ndarray) -> np.ndarray:
    """Tire workload η = |F| / (μmax N) (eq. 2-19)."""
    return np.hypot(fx, fy) / mu_max


def directed_workload(fx: np.ndarray, fy: np.ndarray, theta: np.ndarray, mu_max: np.ndarray) -> np.ndarray:
    """The force component along direction θ over μmax N: at most 1, 1 only on the limit at θ."""
    return (fx * np.cos(theta) + fy * np.sin(theta)) / mu_max


def coasting_direction(lambda_p0: np.ndarray | float) -> np.ndarray:
    """θ of the coasting point (λ = 0, eq. 5-5): acos(λp0/2); 85.41° for λp0 = 0.16."""
    return np.arccos(np.asarray(lambda_p0) / 2.0)


def optimal_slip_pair(theta: np.ndarray, lambda_p0: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """The λ-Method's (λ, α) that puts the force at |λ| = λp0 in direction θ (eqs. 5-1..5-9).

    traction (θ < acos(λp0/2)): α = atan(λp0 sin θ / (1 − λp0 cos θ)),
        λ = 1 − sqrt(1 − 2 λp0 cos θ + λp0²);
    braking (θ ≥ acos(λp0/2)): α = asin(λp0 sin θ), λ = λp0 cos θ + sqrt(1 − λp0² sin² θ) − 1.
    The coasting point and the maximum lateral force (θ = 90°: α = asin λp0,
    λ = sqrt(1 − λp0²) − 1) are these formulas' special cases. θ in [0, π]; a negative θ
    mirrors α.
    """
    theta = np.asarray(theta, dtype=np.float64)
    lp0 = np.asarray(lambda_p0, dtype=np.float64)
    side = np.where(theta < 0.0, -1.0, 1.0)
    theta = np.abs(theta)
    sin_t, cos_t = np.sin(theta), np.cos(theta)
    traction = theta < coasting_direction(lp0)
    alpha = np.where(traction, np.arctan2(lp0 * sin_t, 1.0 - lp0 * cos_t), np.arcsin(lp0 * sin_t))
    slip = np.where(
        traction,
        1.0 - np.sqrt(1.0 - 2.0 * lp0 * cos_t + lp0 * lp0),
        lp0 * cos_t + np.sqrt(1.0 - (lp0 * sin_t) ** 2) - 1.0,
    )
    return slip, side * alpha


def lambda_method_slip_for_angle(
    slip_angle: np.ndarray, lambda_p0: np.ndarray | float, braking: np.ndarray | bool
) -> np.ndarray:
    """The λ-Method's slip ratio at a given slip angle: |λ| = λp0 combined, force forward
    (traction) or backward (braking).

    Solving A/K = λp0 (driving) or A = λp0 (braking) for K at fixed α gives
    traction λ = 1 − (cos α − r), braking λ = cos α − r − 1, r = sqrt(λp0² − sin² α).
    Beyond |sin α| = λp0 the lateral slip alone exceeds λp0 and the thesis' method has no
    answer; r = 0 then picks the least combined slip, continuous with the formula. In braking
    that point's slip velocity is purely lateral (f_x = 0: no braking force at all); in
    traction it is perpendicular to V⃗ (the force at 90° − α).
    """
    alpha = np.abs(np.asarray(slip_angle, dtype=np.float64))
    lp0 = np.asarray(lambda_p0, dtype=np.float64)
    root = np.sqrt(np.maximum(lp0 * lp0 - np.sin(alpha) ** 2, 0.0))
    low = np.cos(alpha) - root
    return np.where(braking, low - 1.0, 1.0 - low)


def _refine_grid(center: np.ndarray, spacing: np.ndarray, points: int) -> np.ndarray:
    """Row-wise grids of `points` values around `center` (..., 1) with `spacing` (..., 1)."""
    return center + spacing * np.linspace(-1.0, 1.0, points)


def _take_best(objective: np.ndarray, *arrays: np.ndarray) -> list[np.ndarray]:
    """Per row (last axis searched), the entries of `arrays` where `objective` is largest."""
    pick = np.argmax(objective, axis=-1)[..., None]
    return [np.take_along_axis(np.broadcast_to(a, objective.shape), pick, axis=-1) for a in arrays]


#: Directed workloads within this of the optimum count as optimal: among them the search
#: returns the least slip (a saturated brush tire, or a combined force on the friction
#: circle, is optimal along a whole line of slips).
OPTIMUM_TOLERANCE = 1e-9


class _RingSearch:
    """Best direction on rings |(λ, α)| = ρ: P(ρ) = max over ψ of p(ρ cos ψ, ρ sin ψ).

    α = ρ sin ψ ≥ 0 (θ ∈ [0, π] needs no negative slip angle); points beyond |λ| ≤ slip_max,
    α ≤ slip_angle_max are projected onto that box. ψ: a 91-point grid on [0, π] and six rounds of 7
    points at a third of the spacing (final spacing 5e-5 rad).
    """

    def __init__(self, model: str, theta: np.ndarray, tire: TireParams, slip_angle_max: float, slip_max: float):
        self.model, self.slip_angle_max, self.slip_max = model, slip_angle_max, slip_max
        self.theta = theta[:, None, None]
        col = tire.column()
        self.tire = TireParams(col.mu_max[..., None], col.lambda_p0[..., None], col.phi[..., None])

    def point(self, rho: np.ndarray, psi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(λ, α) of ring point (ρ, ψ), projected onto the reachable box so that the box's
        edges (a binding steering range, say) are searched exactly."""
        return np.clip(rho * np.cos(psi), -self.slip_max, self.slip_max), np.minimum(
            rho * np.sin(psi), self.slip_angle_max
        )

    def value(self, rho: np.ndarray, psi: np.ndarray) -> np.ndarray:
        fx, fy = tire_forces(self.model, *self.point(rho, psi), self.tire)
        return directed_workload(fx, fy, self.theta, self.tire.mu_max)

    def best(self, rho: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(P, ψ*) for rings rho (N, R): both (N, R)."""
        rho = rho[..., None]
        psi = np.linspace(0.0, np.pi, 91)
        values = self.value(rho, psi)
        best_p, best_psi = _take_best(values, values, psi)
        spacing = np.pi / 90.0
        for _ in range(6):
            grid = _refine_grid(best_psi, spacing, 7)
            values = self.value(rho, grid)
            best_p, best_psi = _take_best(values, values, grid)
            spacing /= 3.0
        return best_p[..., 0], best_psi[..., 0]


def _least_optimal(
    fn: Callable[[np.ndarray], np.ndarray], grid: np.ndarray, rows: int
) -> tuple[np.ndarray, np.ndarray]:
    """The least x ≥ 0 at which fn reaches its maximum over [0, grid[-1]], per row.

    fn maps (rows, K) arguments to (rows, K) values. The maximum is taken on `grid` (ascending
    from 0) and refined by 16 golden-section steps around the best grid point; the least x
    with fn(x) ≥ max − OPTIMUM_TOLERANCE is then found by 24 bisection steps. Returns (x, fn(x)), each (rows,).
    """
    values = fn(np.broadcast_to(grid, (rows, grid.size)))
    k = np.argmax(values, axis=1)
    low, high = grid[np.maximum(k - 1, 0)], grid[np.minimum(k + 1, grid.size - 1)]
    golden = (np.sqrt(5.0) - 1.0) / 2.0
    for _ in range(16):
        a, b = high - golden * (high - low), low + golden * (high - low)
        fa, fb = fn(np.stack([a, b], axis=1)).T
        low, high = np.where(fa >= fb, low, a), np.where(fa >= fb, b, high)
    x_peak = (low + high) / 2.0
    f_peak = fn(x_peak[:, None])[:, 0]
    on_grid = values.max(axis=1) > f_peak
    x_peak, peak = np.where(on_grid, grid[k], x_peak), np.maximum(f_peak, values.max(axis=1))
    # Bisect for the least optimal x between a grid point below the optimum and the first
    # optimal point known: a grid point within tolerance, or else the refined peak.
    good = values >= (peak - OPTIMUM_TOLERANCE)[:, None]
    any_good = good.any(axis=1)
    first = np.argmax(good, axis=1)
    high = np.where(any_good, np.minimum(grid[first], x_peak), x_peak)
    low = np.where(any_good, grid[np.maximum(first - 1, 0)], grid[np.maximum(k - 1, 0)])
    low = np.minimum(low, high)
    for _ in range(24):
        middle = (low + high) / 2.0
        ok = fn(middle[:, None])[:, 0] >= peak - OPTIMUM_TOLERANCE
        low, high = np.where(ok, low, middle), np.where(ok, middle, high)
    return high, fn(high[:, None])[:, 0]


def best_slip_pair(
    model: str, theta: np.ndarray, tire: TireParams, slip_angle_max: float, slip_max: float = 1.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Numerically optimal (λ, α) of `model` for force directions θ (N,) in [0, π].

    Maximises the directed workload p = (f_x cos θ + f_y sin θ)/μmax over |λ| ≤ slip_max,
    0 ≤ α ≤ slip_angle_max, and of the optimal points returns the one with the least slip
    ρ = |(λ, α)|: P(ρ), the best direction on the ring of radius ρ (`_RingSearch`), is
    maximised over ρ by `_least_optimal` on 60 radii. Returns (λ, α, p), each (N,).
    """
    theta = np.asarray(theta, dtype=np.float64)
    rings = _RingSearch(model, theta, tire, slip_angle_max, slip_max)
    radii = np.linspace(0.0, np.hypot(slip_max, slip_angle_max), 61)
    rho, _ = _least_optimal(lambda r: rings.best(r)[0], radii, theta.shape[0])
    p, psi = (x[:, 0] for x in rings.best(rho[:, None]))
    slip, alpha = rings.point(rho, psi)
    return slip, alpha, p


def direction_constrained_workload(
    fx: np.ndarray, fy: np.ndarray, mu_max: np.ndarray, forward: np.ndarray
) -> np.ndarray:
    """η where the longitudinal force points the wanted way (forward: f_x > 0), else 0."""
    sign = np.where(forward, 1.0, -1.0)
    return np.where(sign * fx > 0.0, workload(fx, fy, mu_max), 0.0)


def best_slip_for_angle(
    model: str, slip_angle: np.ndarray, tire: TireParams, forward: np.ndarray, slip_max: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """Numerically best slip ratio of `model` at slip angles (N, G): the least |λ| that
    maximises the workload η with the longitudinal force forward (traction, λ ≥ 0) or
    backward (braking, λ ≤ 0), `forward` (N,) (`_least_optimal` on 80 steps of |λ| up to
    slip_max). Returns (λ, η), each (N, G).
    """
    slip_angle = np.asarray(slip_angle, dtype=np.float64)
    n, g = slip_angle.shape
    col = tire.column()
    flat = TireParams(*(np.broadcast_to(x, (n, g)).reshape(-1, 1) for x in (col.mu_max, col.lambda_p0, col.phi)))
    direction = np.repeat(np.asarray(forward, dtype=bool), g)[:, None]
    sign = np.where(direction, 1.0, -1.0)
    alpha = slip_angle.reshape(-1, 1)

    def value(magnitude: np.ndarray) -> np.ndarray:
        fx, fy = tire_forces(model, sign * magnitude, alpha, flat)
        return direction_constrained_workload(fx, fy, flat.mu_max, direction)

    magnitude, eta = _least_optimal(value, np.linspace(0.0, slip_max, 81), n * g)
    return (sign[:, 0] * magnitude).reshape(n, g), eta.reshape(n, g)
