"""Tire slip and pure longitudinal friction curves (docs/design.md#tires, Fuse-thesis §2.2).

Every function is a pure, batched numpy function: arguments broadcast against each other and
the leading axis is the environment index. Derivatives are returned where the integrator
needs them (the semi-implicit wheel update in `longitudinal.py`).
"""

from __future__ import annotations

import numpy as np

#: Denominator floor of the slip ratio [m/s]. Near standstill |V_w| and |V| both vanish and the
#: textbook definition is 0/0; flooring the denominator at 0.1 m/s keeps |λ| ≤ 1 everywhere
#: (a wheel spinning at 0.1 m/s on a car at rest has λ = 1) and is below every speed the
#: environments start from.
SLIP_SPEED_FLOOR = 0.1
#: Shape factor C of the Magic Formula curves (docs/design.md#tires; C = 1.65, E = 0: λp0 = 0.16 at
#: B = 8.777).
MF_SHAPE = 1.65


def _slip_terms(wheel_speed: np.ndarray, vehicle_speed: np.ndarray) -> tuple[np.ndarray, ...]:
    """λ (clipped), the unclipped ratio, |V_w|, the floored |V| and 1/denominator."""
    abs_wheel = np.abs(wheel_speed)
    other = np.maximum(np.abs(vehicle_speed), SLIP_SPEED_FLOOR)
    inv = 1.0 / np.maximum(abs_wheel, other)
    raw = (wheel_speed - vehicle_speed) * inv
    return np.minimum(np.maximum(raw, -1.0), 1.0), raw, abs_wheel, other, inv


def slip_ratio(wheel_speed: np.ndarray, vehicle_speed: np.ndarray) -> np.ndarray:
    """Longitudinal slip ratio λ = (V_w − V) / max(|V_w|, |V|) (Fuse-thesis eqs. 2-15, 3-1).

    Args:
        wheel_speed: wheel rolling speed V_w = r·ω [m/s].
        vehicle_speed: ground speed of the wheel centre V [m/s].

    Returns:
        λ in [−1, 1]; positive when driving (V_w > V), negative when braking. When wheel and
        car move in opposite directions the formula gives |λ| up to 2; that is clipped to 1
        (a wheel spinning backwards is fully sliding, and the λ-μ curves end at |λ| = 1).
    """
    return _slip_terms(wheel_speed, vehicle_speed)[0]


def slip_ratio_and_slope(wheel_speed: np.ndarray, vehicle_speed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Slip ratio (see `slip_ratio`) and its derivative ∂λ/∂V_w (for the implicit wheel update).

    In the driving branch (|V_w| is the denominator) λ = 1 − V/V_w and ∂λ/∂V_w = V/V_w²;
    in the braking branch (|V| or the floor is the denominator) ∂λ/∂V_w = 1/denominator;
    where λ is clipped the derivative is 0.
    """
    slip, raw, abs_wheel, other, inv = _slip_terms(wheel_speed, vehicle_speed)
    slope = np.where(abs_wheel >= other, vehicle_speed * np.sign(wheel_speed) * inv * inv, inv)
    return slip, slope * (slip == raw)


def wheel_speed_for_slip(vehicle_speed: np.ndarray, slip: np.ndarray) -> np.ndarray:
    """Wheel speed that realises a slip ratio at a vehicle speed: the inverse of `slip_ratio`.

    Driving (λ ≥ 0): V_w = V / (1 − λ)  (the SRC reference of Fuse-thesis Fig. 18);
    braking (λ < 0): V_w = V (1 + λ). The branch follows from which speed is the denominator.
    """
    driving = slip >= 0.0
    safe = np.where(driving, 1.0 - np.minimum(slip, 0.99), 1.0)
    return np.where(driving, vehicle_speed / safe, vehicle_speed * (1.0 + slip))


def magic_formula(
    slip: np.ndarray, mu_max: np.ndarray, b: np.ndarray, c: np.ndarray, e: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Pacejka Magic Formula μ = μmax·sin(C·atan(Bλ − E(Bλ − atan Bλ))) and dμ/dλ.

    With E = 0 the peak lies at Bλp0 = tan(π/(2C)) (docs/design.md#tires).
    """
    b_slip = b * slip
    atan_b_slip = np.arctan(b_slip)
    phi = b_slip - e * (b_slip - atan_b_slip)
    dphi = b - e * (b - b / (1.0 + b_slip * b_slip))
    angle = c * np.arctan(phi)
    mu = mu_max * np.sin(angle)
    dmu = mu_max * np.cos(angle) * c * dphi / (1.0 + phi * phi)
    return mu, dmu


def magic_formula_stiffness(lambda_p0: np.ndarray | float, c: float | None = None) -> np.ndarray | float:
    """B that puts the Magic Formula's peak (E = 0) at slip λp0: B = tan(π/(2C)) / λp0 (batched)."""
    return np.tan(np.pi / (2.0 * (MF_SHAPE if c is None else c))) / lambda_p0


def burckhardt(slip: np.ndarray, c1: np.ndarray, c2: np.ndarray, c3: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Burckhardt curve μ = c1(1 − e^(−c2 λ)) − c3 λ for λ ≥ 0, odd in λ, and dμ/dλ."""
    abs_slip = np.abs(slip)
    decay = np.exp(-c2 * abs_slip)
    mu = np.sign(slip) * (c1 * (1.0 - decay) - c3 * abs_slip)
    dmu = c1 * c2 * decay - c3
    return mu, dmu


def burckhardt_peak(c1: float, c2: float, c3: float) -> tuple[float, float]:
    """Peak slip and peak friction (λp, μmax) of a Burckhardt curve.

    dμ/dλ = 0 at λp = ln(c1 c2 / c3) / c2. A curve with c3 = 0 (ice) rises monotonically to
    c1; its "peak" is taken where μ reaches 99 % of c1, λp = ln(100)/c2, and μmax = c1 (the
    supremum), so an SRC at λp gets 0.99 of the limit.
    """
    if c3 <= 0.0:
        return float(np.log(100.0) / c2), float(c1)
    slip_peak = float(np.log(c1 * c2 / c3) / c2)
    mu_peak = float(c1 * (1.0 - np.exp(-c2 * slip_peak)) - c3 * slip_peak)
    return slip_peak, mu_peak
