"""Tractor half-car with a semi-active hydro-pneumatic front axle (docs/design.md#tractor-half-car, Lee-thesis
eqs. 5–7, Tables 2 and 9).

Degrees of freedom (all relative to the static equilibrium, up positive):
body heave y at the body's CG, pitch θ (nose up positive), front axle height z_f. The
tractor's rear axle has no suspension: its 900 kg are rigidly attached to the body at the
rear axle (b behind the CG), so only the rear tire is a spring there. With the body's
kinetic energy ½m_s ẏ² + ½I θ̇² + ½m_r (ẏ − bθ̇)² the body's mass matrix is

    M = [[m_s + m_r, −m_r b], [−m_r b, I + m_r b²]]    (eq. 5 with a rigid rear axle)

and the generalised forces are Q_y = F_s + F_tr − (m_s + m_r) g,
Q_θ = a F_s − b F_tr + m_r g b, with F_s the suspension force on the body at the front
axle (a ahead of the CG) and F_tr the rear tire force. The front axle: m_f z̈_f = F_tf − F_s − m_f g.

Tires (eq. 7), unilateral: F_t = max(0, k_t δ + c_t δ̇), δ the tire's compression (static
compression plus road height minus wheel height): a tire cannot pull the road.

Suspension force F_s = F_spring(s) + c ṡ + F_stop(s), s = z_f − (y + aθ) the compression.
The spring is the hydro-pneumatic cylinder pair (piston side and rod side, each with an
accumulator, polytropic gas n = 1.4) or its linearisation k_f. The end stops are stiff
rubber buffers beyond ±55 mm. The damping c ≥ 0 comes from the proportional valve
(`valve_response`): the damper can only dissipate, c ṡ · ṡ ≥ 0 at every substep.

Arrays have any leading shape (the environments use (N, 2): the controlled tractor and its
passive twin on the same road). Integration is semi-implicit Euler: velocities from the
forces at the old state, then positions from the new velocities; stable and accurate at the
default 1 ms substep for the 7 Hz wheel hop and the ≈ 14 Hz mode of the axle on its end-stop
buffer (tests/test_halfcar.py); `explicit_step_limits` gives the two numbers the
environments bound to keep the explicit scheme stable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs.core.batch import BatchState, batch_field
from envs.core.constants import BAR, GRAVITY


@dataclass(frozen=True)
class TractorParams:
    """Tractor half-car, Lee-thesis Table 9 and the front-axle hardware (docs/design.md#tractor-half-car).

    Attributes (SI units): body_mass m_s, front_axle_mass m_f, rear_axle_mass m_r [kg];
    pitch_inertia I [kg m²]; cg_to_front a, cg_to_rear b [m]; tire_stiffness k_t [N/m] and
    tire_damping c_t [N s/m] per axle; spring_model "gas" or "linear"; linear_stiffness k_f
    [N/m]; cylinders, piston_diameter, rod_diameter [m]; precharge_piston, precharge_rod
    [Pa]; accumulator_piston, accumulator_rod [m³] [assumed]; rod_pressure: rod-side static
    pressure set by the levelling valve [Pa] [assumed]; polytropic n; travel ±s_max [m];
    endstop_stiffness [N/m] and endstop_damping [N s/m] of the rubber buffers [assumed];
    passive_damping [N s/m]: the passive reference.
    """

    body_mass: float = 3600.0
    front_axle_mass: float = 400.0
    rear_axle_mass: float = 900.0
    pitch_inertia: float = 8000.0
    cg_to_front: float = 1.2
    cg_to_rear: float = 1.5
    tire_stiffness: float = 460e3
    tire_damping: float = 5000.0
    spring_model: str = "gas"
    linear_stiffness: float = 3.0e5
    cylinders: int = 2
    piston_diameter: float = 0.050
    rod_diameter: float = 0.032
    precharge_piston: float = 50 * BAR
    precharge_rod: float = 15 * BAR
    accumulator_piston: float = 0.8e-3
    accumulator_rod: float = 1.0e-3
    rod_pressure: float = 30 * BAR
    polytropic: float = 1.4
    travel: float = 0.055
    endstop_stiffness: float = 2.0e6
    endstop_damping: float = 2.0e4
    passive_damping: float = 1.5e4

    @property
    def wheelbase(self) -> float:
        return self.cg_to_front + self.cg_to_rear

    @property
    def front_sprung_load(self) -> float:
        """Static suspension force [N]: the body's share on the front axle, m_s g b/(a + b)."""
        return self.body_mass * GRAVITY * self.cg_to_rear / self.wheelbase

    @property
    def rear_tire_load(self) -> float:
        return (self.body_mass + self.rear_axle_mass) * GRAVITY - self.front_sprung_load

    @property
    def front_tire_load(self) -> float:
        return self.front_sprung_load + self.front_axle_mass * GRAVITY


#: Physical ranges [low, high] of every overridable TractorParams field (SI units; the
#: spring_model is a keyword of its own): compact (≈ 1.5 t) to large (≈ 25 t) agricultural
#: tractors with a suspended front axle, their tyres, hydro-pneumatic cylinders and buffers.
TRACTOR_BOUNDS: dict[str, tuple[float, float]] = {
    "body_mass": (500.0, 20000.0),  # sprung body, ballast included
    "front_axle_mass": (50.0, 2000.0),  # axle, final drives and wheels
    "rear_axle_mass": (100.0, 5000.0),
    "pitch_inertia": (100.0, 100000.0),  # m_s k², radius of gyration ≈ 0.4–2 m
    "cg_to_front": (0.3, 2.5),  # wheelbases 1.5–4 m with the CG between the axles
    "cg_to_rear": (0.3, 2.5),
    "tire_stiffness": (1e5, 3e6),  # radial, per axle: low-pressure flotation to road tyres
    "tire_damping": (0.0, 2e4),
    "linear_stiffness": (2e4, 3e6),
    "cylinders": (1, 4),
    "piston_diameter": (0.025, 0.16),
    "rod_diameter": (0.012, 0.12),
    "precharge_piston": (2 * BAR, 200 * BAR),
    "precharge_rod": (2 * BAR, 200 * BAR),
    "accumulator_piston": (0.1e-3, 10e-3),  # 0.1–10 l
    "accumulator_rod": (0.1e-3, 10e-3),
    "rod_pressure": (2 * BAR, 250 * BAR),
    "polytropic": (1.0, 1.7),  # isothermal to adiabatic nitrogen (real-gas up to ≈ 1.7)
    "travel": (0.02, 0.15),
    "endstop_stiffness": (1e5, 2e7),
    "endstop_damping": (0.0, 2e5),
    "passive_damping": (0.0, 2e5),
}
#: TractorParams fields that are whole numbers.
TRACTOR_INTEGER_FIELDS = ("cylinders",)
#: Highest static piston-side pressure: the rating of mobile hydraulics.
STATIC_PRESSURE_MAX = 350 * BAR
#: Least gas volume at full travel, as a fraction of its static volume: the polytropic law
#: holds with gas left in the accumulator (MIN_GAS_FRACTION clamps beyond).
GAS_RESERVE = 0.4
#: Largest static tyre deflection [m]: beyond it the tyre's linear spring is no model.
TIRE_DEFLECTION_MAX = 0.12


@dataclass(frozen=True)
class ValveParams:
    """Proportional damping valve (HUSCO, Lee-thesis Table 2; docs/design.md#gas-spring-and-valve).

    Command current 0…current_max [A]; below the threshold current the valve is fully open
    (c_min); above it the damping rises linearly to c_max at current_max [assumed linear
    map]. A play operator of width `hysteresis` [A] and a first-order lag `time_constant`
    [s] (10 % step response < 100 ms: τ = 30 ms [assumed]) sit between command and effect.
    """

    current_max: float = 1.5
    threshold: float = 0.575
    hysteresis: float = 0.035
    time_constant: float = 0.03
    damping_min: float = 5e3
    damping_max: float = 3e4


@dataclass
class HalfCarState:
    """Mutable batch state, arrays of one shape: heave y, pitch θ, front axle z_f and rates."""

    heave: np.ndarray
    heave_rate: np.ndarray
    pitch: np.ndarray
    pitch_rate: np.ndarray
    axle: np.ndarray
    axle_rate: np.ndarray

    @classmethod
    def zeros(cls, shape: tuple[int, ...]) -> "HalfCarState":
        return cls(*(np.zeros(shape) for _ in range(6)))

    def arrays(self) -> tuple[np.ndarray, ...]:
        return (self.heave, self.heave_rate, self.pitch, self.pitch_rate, self.axle, self.axle_rate)


@dataclass
class ValveState(BatchState):
    """Lagged current [A] and the play operator's output current [A] (what sets c), per row."""

    lagged: np.ndarray = batch_field()
    effective: np.ndarray = batch_field()


@dataclass(frozen=True)
class GasSpring:
    """Static operating point of the hydro-pneumatic cylinders: pressures [Pa], effective
    areas [m²] and gas volumes [m³] of the piston and rod sides at s = 0."""

    piston_pressure: float
    piston_area: float
    piston_gas: float
    rod_pressure: float
    rod_area: float
    rod_gas: float
    polytropic: float

    @property
    def stiffness(self) -> float:
        """Linearised stiffness at s = 0: n p A²/V summed over both sides [N/m]."""
        n = self.polytropic
        return n * (
            self.piston_pressure * self.piston_area**2 / self.piston_gas
            + self.rod_pressure * self.rod_area**2 / self.rod_gas
        )


def cylinder_areas(params: TractorParams) -> tuple[float, float]:
    """Effective (piston side, rod side) areas of all cylinders together [m²]."""
    piston_area = params.cylinders * np.pi * params.piston_diameter**2 / 4
    rod_area = params.cylinders * np.pi * (params.piston_diameter**2 - params.rod_diameter**2) / 4
    return piston_area, rod_area


def static_piston_pressure(params: TractorParams) -> float:
    """Piston-side pressure at rest [Pa]: it carries the front sprung load and the rod side."""
    piston_area, rod_area = cylinder_areas(params)
    return (params.front_sprung_load + params.rod_pressure * rod_area) / piston_area


def gas_spring(params: TractorParams) -> GasSpring:
    """Operating point: the rod side sits at its levelled pressure, the piston side carries the
    static load; each accumulator's gas was compressed slowly (isothermally) from its precharge."""
    problems = gas_spring_problems(params)
    if problems:
        raise ValueError("gas spring: " + "; ".join(problems))
    piston_area, rod_area = cylinder_areas(params)
    piston_pressure = static_piston_pressure(params)
    piston_gas = params.accumulator_piston * params.precharge_piston / piston_pressure
    rod_gas = params.accumulator_rod * params.precharge_rod / params.rod_pressure
    return GasSpring(
        piston_pressure, piston_area, piston_gas, params.rod_pressure, rod_area, rod_gas, params.polytropic
    )


def gas_spring_problems(params: TractorParams) -> list[str]:
    """Why the cylinders cannot carry this tractor at rest (empty when they can), in field names."""
    if params.rod_diameter >= params.piston_diameter:
        return [f"rod_diameter={params.rod_diameter} must be below piston_diameter={params.piston_diameter}"]
    pressure, bar = static_piston_pressure(params), BAR
    problems = []
    if pressure < params.precharge_piston:
        problems.append(
            f"the static piston-side pressure {pressure / bar:.1f} bar (front load and rod_pressure over the "
            f"piston area) is below precharge_piston={params.precharge_piston / bar:g} bar: the accumulator's "
            "precharge must be below its static pressure"
        )
    if pressure > STATIC_PRESSURE_MAX:
        problems.append(
            f"the static piston-side pressure {pressure / bar:.0f} bar exceeds the {STATIC_PRESSURE_MAX / bar:.0f} bar "
            "mobile hydraulics are rated for: raise piston_diameter or cylinders, or lower the load or rod_pressure"
        )
    if params.rod_pressure < params.precharge_rod:
        problems.append(
            f"rod_pressure={params.rod_pressure / bar:g} bar is below precharge_rod={params.precharge_rod / bar:g} "
            "bar: the accumulator's precharge must be below its static pressure"
        )
    return problems


def tractor_problems(params: TractorParams) -> list[str]:
    """Why the model cannot represent this tractor (empty when it can), in field names: the
    cylinders must carry it at rest with gas left at full travel, the tyres must deflect less
    than TIRE_DEFLECTION_MAX at rest."""
    problems = []
    for axle, load in (("front", params.front_tire_load), ("rear", params.rear_tire_load)):
        if load / params.tire_stiffness > TIRE_DEFLECTION_MAX:
            deflection = load / params.tire_stiffness
            problems.append(
                f"the static {axle} tyre deflection {deflection:.3f} m (its load over tire_stiffness) exceeds "
                f"{TIRE_DEFLECTION_MAX} m: raise tire_stiffness or lower the masses"
            )
    if params.spring_model != "gas":
        return problems
    gas_problems = gas_spring_problems(params)
    if gas_problems:
        return problems + gas_problems
    gas = gas_spring(params)
    for side, area, volume, key in (
        ("piston", gas.piston_area, gas.piston_gas, "accumulator_piston"),
        ("rod", gas.rod_area, gas.rod_gas, "accumulator_rod"),
    ):
        left = 1.0 - area * params.travel / volume
        if left < GAS_RESERVE:
            problems.append(
                f"the {side}-side gas keeps {100 * max(left, 0.0):.0f} % of its static volume at full travel, below "
                f"{100 * GAS_RESERVE:.0f} %: raise {key} or lower travel or the cylinders' size"
            )
    return problems


#: Smallest gas volume as a fraction of its static volume: keeps the polytropic law finite for
#: compressions far beyond the end stop (which the buffers prevent in practice).
MIN_GAS_FRACTION = 0.2


def spring_force(compression: np.ndarray, params: TractorParams, gas: GasSpring) -> np.ndarray:
    """Suspension spring force on the body [N] (static load included) at compression s [m]."""
    if params.spring_model == "linear":
        return params.front_sprung_load + params.linear_stiffness * compression
    n = gas.polytropic
    piston_volume = np.maximum(gas.piston_gas - gas.piston_area * compression, MIN_GAS_FRACTION * gas.piston_gas)
    rod_volume = np.maximum(gas.rod_gas + gas.rod_area * compression, MIN_GAS_FRACTION * gas.rod_gas)
    piston = gas.piston_pressure * gas.piston_area * (gas.piston_gas / piston_volume) ** n
    rod = gas.rod_pressure * gas.rod_area * (gas.rod_gas / rod_volume) ** n
    return piston - rod


def endstop_force(compression: np.ndarray, compression_rate: np.ndarray, params: TractorParams) -> np.ndarray:
    """Rubber buffer force beyond ±travel [N]: stiffness plus damping while in contact, never
    pulling (a buffer cannot hold the axle back once it separates)."""
    overrun = np.maximum(compression - params.travel, 0.0) + np.minimum(compression + params.travel, 0.0)
    force = params.endstop_stiffness * overrun + params.endstop_damping * compression_rate * (overrun != 0.0)
    return np.where(overrun > 0, np.maximum(force, 0.0), np.minimum(force, 0.0))


def tire_force(compression: np.ndarray, compression_rate: np.ndarray, params: TractorParams) -> np.ndarray:
    """Unilateral tire force [N] (eq. 7): k_t δ + c_t δ̇ while in contact (δ > 0), never
    below zero: a tire off the ground, or leaving it, cannot pull the road."""
    force = np.maximum(params.tire_stiffness * compression + params.tire_damping * compression_rate, 0.0)
    return np.where(compression > 0.0, force, 0.0)


# ------------------------------------------------------------------------------ valve
def damping_from_current(current: np.ndarray, valve: ValveParams) -> np.ndarray:
    """Valve map: c_min up to the threshold current, then linear to c_max at current_max."""
    opening = np.clip((current - valve.threshold) / (valve.current_max - valve.threshold), 0.0, 1.0)
    return valve.damping_min + (valve.damping_max - valve.damping_min) * opening


def current_for_damping(damping: np.ndarray, valve: ValveParams) -> np.ndarray:
    """Inverse valve map on [c_min, c_max]: the current that sets damping c (at c_min, the threshold)."""
    opening = np.clip((damping - valve.damping_min) / (valve.damping_max - valve.damping_min), 0.0, 1.0)
    return valve.threshold + opening * (valve.current_max - valve.threshold)


def command_for_damping(damping: np.ndarray, valve: ValveParams) -> np.ndarray:
    """The action in [−1, 1] (current 0…current_max) that asks the valve for damping c."""
    return 2.0 * current_for_damping(damping, valve) / valve.current_max - 1.0


def damping_for_force(force: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """The damping c ≥ 0 [N s/m] whose body force c ṡ (ṡ the deflection rate, compression +; the force
    pushes the body up, the axle down) is the wanted `force` where a semi-active damper can give it
    (force · ṡ > 0), else 0: it only dissipates. The semi-active laws (sky-hook, ground-hook, the clipped
    optimal) and PreviewSuspension-v0's `action_mode="damping_force"` ask this of the wanted force, then
    clip c to the valve's range."""
    moving = rate != 0.0
    return np.where(moving, np.maximum(force / np.where(moving, rate, 1.0), 0.0), 0.0)


def semi_active_damping(force: np.ndarray, rate: np.ndarray, valve: ValveParams) -> np.ndarray:
    """The valve's damping nearest to the wanted body `force` at deflection rate ṡ: `damping_for_force`
    clipped to [c_min, c_max] (a force of the wrong sign → c_min, too much → c_max). The clipped-optimal
    law (lq_preview) and `action_mode="damping_force"` both convert a wanted force with this."""
    return np.clip(damping_for_force(force, rate), valve.damping_min, valve.damping_max)


def current_from_command(command: np.ndarray, valve: ValveParams) -> np.ndarray:
    """Action in [−1, 1] → commanded current 0…current_max [A]."""
    return 0.5 * (np.clip(command, -1.0, 1.0) + 1.0) * valve.current_max


def valve_response(state: ValveState, current: np.ndarray, valve: ValveParams, dt: float, substeps: int) -> np.ndarray:
    """Damping c [N s/m] (N, substeps) at the ends of `substeps` substeps of dt under a
    commanded current (N,) held over them; advances `state` in place.

    The lag is exact: i(t) = i_cmd + (i_0 − i_cmd) e^(−t/τ). Under a held command the
    lagged current is monotone, and then the play operator's sequential update
    e_k = clip(e_{k−1}, i_k − h/2, i_k + h/2) equals clip(e_0, i_k − h/2, i_k + h/2): one
    vectorised expression for all substeps."""
    decay = np.exp(-dt * np.arange(1, substeps + 1) / valve.time_constant)
    lagged = current[:, None] + (state.lagged - current)[:, None] * decay
    half = 0.5 * valve.hysteresis
    effective = np.clip(state.effective[:, None], lagged - half, lagged + half)
    state.lagged[:] = lagged[:, -1]
    state.effective[:] = effective[:, -1]
    return damping_from_current(effective, valve)


# ------------------------------------------------------------------------------ body
@dataclass(frozen=True)
class HalfCarForces:
    """Forces [N] and accelerations [m/s², rad/s²] of one substep (for sensors, rewards and
    metrics). body_accel is the body's vertical acceleration above the front axle, ÿ + aθ̈:
    where the body accelerometer sits and what the front suspension isolates."""

    suspension: np.ndarray
    damper: np.ndarray
    front_tire: np.ndarray
    rear_tire: np.ndarray
    compression: np.ndarray
    compression_rate: np.ndarray
    heave_accel: np.ndarray
    pitch_accel: np.ndarray
    axle_accel: np.ndarray
    endstop: np.ndarray
    body_accel: np.ndarray


def body_mass_matrix(params: TractorParams) -> np.ndarray:
    """The body's 2×2 mass matrix M (heave, pitch) with the rigid rear axle (eq. 5)."""
    m, b = params.rear_axle_mass, params.cg_to_rear
    return np.array([[params.body_mass + m, -m * b], [-m * b, params.pitch_inertia + m * b * b]])


def halfcar_forces(
    state: HalfCarState,
    damping: np.ndarray,
    road_front: np.ndarray,
    road_front_rate: np.ndarray,
    road_rear: np.ndarray,
    road_rear_rate: np.ndarray,
    params: TractorParams,
    gas: GasSpring,
    mass_inverse: np.ndarray,
) -> HalfCarForces:
    """Forces and accelerations at the current state (eqs. 5–7). Road heights [m] and their
    time rates [m/s] under the front and rear tires; damping c ≥ 0 [N s/m]."""
    a, b = params.cg_to_front, params.cg_to_rear
    compression = state.axle - (state.heave + a * state.pitch)
    compression_rate = state.axle_rate - (state.heave_rate + a * state.pitch_rate)
    damper = damping * compression_rate
    endstop = endstop_force(compression, compression_rate, params)
    suspension = spring_force(compression, params, gas) + damper + endstop
    front_static = params.front_tire_load / params.tire_stiffness
    rear_static = params.rear_tire_load / params.tire_stiffness
    front_tire = tire_force(front_static + road_front - state.axle, road_front_rate - state.axle_rate, params)
    rear_height = state.heave - b * state.pitch
    rear_tire = tire_force(
        rear_static + road_rear - rear_height, road_rear_rate - (state.heave_rate - b * state.pitch_rate), params
    )
    body_weight = (params.body_mass + params.rear_axle_mass) * GRAVITY
    force_heave = suspension + rear_tire - body_weight
    moment_pitch = a * suspension - b * rear_tire + params.rear_axle_mass * GRAVITY * b
    heave_accel = mass_inverse[0, 0] * force_heave + mass_inverse[0, 1] * moment_pitch
    pitch_accel = mass_inverse[1, 0] * force_heave + mass_inverse[1, 1] * moment_pitch
    axle_accel = (front_tire - suspension) / params.front_axle_mass - GRAVITY
    body_accel = heave_accel + a * pitch_accel
    return HalfCarForces(
        suspension,
        damper,
        front_tire,
        rear_tire,
        compression,
        compression_rate,
        heave_accel,
        pitch_accel,
        axle_accel,
        endstop,
        body_accel,
    )


def halfcar_step(state: HalfCarState, forces: HalfCarForces, dt: float) -> None:
    """Semi-implicit Euler update of `state` in place from `forces` (computed at this state)."""
    state.heave_rate += forces.heave_accel * dt
    state.pitch_rate += forces.pitch_accel * dt
    state.axle_rate += forces.axle_accel * dt
    state.heave += state.heave_rate * dt
    state.pitch += state.pitch_rate * dt
    state.axle += state.axle_rate * dt


def spring_stiffness_max(params: TractorParams, gas: GasSpring | None) -> float:
    """Largest tangent stiffness of the suspension spring within ±travel [N/m]: the gas
    spring stiffens towards either end (the piston side at bump, the rod side at rebound),
    and its stiffness is convex in s, so the larger end value is the maximum."""
    if params.spring_model == "linear" or gas is None:
        return params.linear_stiffness

    def side(pressure: float, area: float, volume: float, s: float) -> float:
        """n p A² V^n / (V − A s)^(n+1): d/ds of p A (V/(V − A s))^n."""
        n = gas.polytropic
        return n * pressure * area**2 * volume**n / (volume - area * s) ** (n + 1)

    def tangent(s: float) -> float:
        piston = side(gas.piston_pressure, gas.piston_area, gas.piston_gas, s)
        return piston + side(gas.rod_pressure, gas.rod_area, gas.rod_gas, -s)

    return max(tangent(params.travel), tangent(-params.travel))


def explicit_step_limits(params: TractorParams, valve: ValveParams, dt: float) -> tuple[float, float]:
    """(ω_max dt, max eig(M⁻¹C) dt) of the linearised tractor at its stiffest and most damped:
    the suspension at its spring's largest stiffness within the travel plus the end-stop
    buffer, the damper at damping_max plus the buffer's damping, both tyres in contact. The
    semi-implicit Euler update of one mode is stable for (ω dt)² + 2 c dt/m < 4; the
    environments require ≤ 0.5 and ≤ 1 for accuracy margin. The largest mode is usually the
    front axle's on its buffer, but a light body pitching on stiff tyres can be faster."""
    gas = gas_spring(params) if params.spring_model == "gas" else None
    suspension = spring_stiffness_max(params, gas) + params.endstop_stiffness
    mass, damp, stiff = linear_matrices(params, valve.damping_max + params.endstop_damping, suspension)
    omega_sq = np.linalg.eigvals(np.linalg.solve(mass, stiff)).real.max()
    rate = np.linalg.eigvals(np.linalg.solve(mass, damp)).real.max()
    return float(np.sqrt(omega_sq) * dt), float(rate * dt)


def linear_matrices(
    params: TractorParams, damping: float, suspension_stiffness: float | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, C, K) of the model linearised in coordinates (y, θ, z_f), damper c; the suspension
    stiffness is the spring's at rest unless given."""
    a, b = params.cg_to_front, params.cg_to_rear
    k_s = suspension_stiffness
    if k_s is None:
        k_s = params.linear_stiffness if params.spring_model == "linear" else gas_spring(params).stiffness
    k_t, c_t = params.tire_stiffness, params.tire_damping
    mass = np.zeros((3, 3))
    mass[:2, :2] = body_mass_matrix(params)
    mass[2, 2] = params.front_axle_mass
    front_vec = np.array([-1.0, -a, 1.0])  # ∂s/∂q of the compression s = z_f − y − aθ
    rear_vec = np.array([1.0, -b, 0.0])  # ∂/∂q of the rear wheel height y − bθ
    tire_vec = np.array([0.0, 0.0, 1.0])  # ∂/∂q of the front wheel height

    def assemble(k_susp: float, k_tire: float) -> np.ndarray:
        return k_susp * np.outer(front_vec, front_vec) + k_tire * (
            np.outer(rear_vec, rear_vec) + np.outer(tire_vec, tire_vec)
        )

    return mass, assemble(damping, c_t), assemble(k_s, k_t)


def modal_frequencies(params: TractorParams, damping: float = 0.0) -> np.ndarray:
    """Modal frequencies [Hz] of the linearised tractor, ascending (bounce, pitch, wheel hop).

    damping = 0: undamped natural frequencies (eigenvalues of M⁻¹K; the tire damping is
    left out too). Otherwise the damped frequencies |Im s| of the state-space eigenvalues."""
    mass, damp, stiff = linear_matrices(params, damping)
    if damping == 0.0:
        omega_sq = np.linalg.eigvals(np.linalg.solve(mass, stiff)).real
        return np.sort(np.sqrt(omega_sq)) / (2 * np.pi)
    n = mass.shape[0]
    system = np.zeros((2 * n, 2 * n))
    system[:n, n:] = np.eye(n)
    system[n:, :n] = -np.linalg.solve(mass, stiff)
    system[n:, n:] = -np.linalg.solve(mass, damp)
    eig = np.linalg.eigvals(system)
    return np.sort(np.abs(eig.imag[eig.imag > 0])) / (2 * np.pi)
