"""Road surfaces and friction maps μmax(X) (docs/design.md#tires).

A surface is a λ-μ curve. Two families are supported, and a surface is stored as one parameter
vector that holds both (the unused family's amplitude is zero), so a batch of environments can
mix surfaces without Python branching:

    columns  MU_MAX, SLIP_PEAK | MF_D, MF_B, MF_C, MF_E | BK_C1, BK_C2, BK_C3

A friction map is a base surface plus patches ``[x_start, x_end)`` along the road; a later patch
overrides an earlier one where they overlap. Wheels look the surface up at their own position,
so a patch reaches the front axle first.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence, Union

import numpy as np

from envs.core.batch import BatchState, batch_field, shared_field
from envs.core.tires.curves import MF_SHAPE, burckhardt, burckhardt_peak, magic_formula, magic_formula_stiffness

MU_MAX, SLIP_PEAK, MF_D, MF_B, MF_C, MF_E, BK_C1, BK_C2, BK_C3 = range(9)
N_SURFACE_PARAMS = 9


@dataclass(frozen=True)
class Surface:
    """One road surface: a λ-μ curve with its peak (μmax at slip λp)."""

    name: str
    params: tuple[float, ...]

    @property
    def mu_max(self) -> float:
        return self.params[MU_MAX]

    @property
    def slip_peak(self) -> float:
        return self.params[SLIP_PEAK]

    @property
    def vector(self) -> np.ndarray:
        return np.asarray(self.params, dtype=np.float64)


def burckhardt_surface(name: str, c1: float, c2: float, c3: float) -> Surface:
    """A Burckhardt surface μ(λ) = c1(1 − e^(−c2 λ)) − c3 λ."""
    slip_peak, mu_peak = burckhardt_peak(c1, c2, c3)
    return Surface(name, (mu_peak, slip_peak, 0.0, 0.0, 0.0, 0.0, c1, c2, c3))


def magic_formula_surface(mu_max: float, lambda_p0: float, c: float = MF_SHAPE, name: str = "") -> Surface:
    """A Magic Formula surface (E = 0) with peak μmax at slip λp0 (C = 1.65, docs/design.md#tires)."""
    b = float(magic_formula_stiffness(lambda_p0, c))
    label = name or f"mu={mu_max:g}"
    return Surface(label, (mu_max, lambda_p0, mu_max, b, c, 0.0, 0.0, 0.0, 0.0))


#: The standard Burckhardt table (docs/design.md#tires). Their peak slips differ (0.015 on ice to 0.40
#: on dry cobblestone), which is what makes a learned slip controller worth having.
SURFACES: dict[str, Surface] = {
    s.name: s
    for s in (
        burckhardt_surface("dry_asphalt", 1.2801, 23.99, 0.52),
        burckhardt_surface("wet_asphalt", 0.857, 33.822, 0.347),
        burckhardt_surface("dry_cobblestone", 1.3713, 6.4565, 0.6691),
        burckhardt_surface("wet_cobblestone", 0.4004, 33.708, 0.1204),
        burckhardt_surface("snow", 0.1946, 94.129, 0.0646),
        burckhardt_surface("ice", 0.05, 306.39, 0.0),
    )
}

SurfaceSpec = Union[str, float, int, Surface]


def register_surface(surface: Surface) -> None:
    """Add a surface to the library (used for the calibrated E-Runner track surface)."""
    SURFACES[surface.name] = surface


#: Peak friction coefficients a road may have: from polished ice to a racing tire on dry asphalt.
MU_MAX_RANGE = (0.01, 2.0)


def is_mu_max(value: Any) -> bool:
    """A plain number within MU_MAX_RANGE."""
    return (
        isinstance(value, (int, float)) and not isinstance(value, bool) and MU_MAX_RANGE[0] <= value <= MU_MAX_RANGE[1]
    )


def resolve_surface(spec: SurfaceSpec, lambda_p0: float) -> Surface:
    """A library name, a Surface, or a number μmax (Magic Formula with peak at λp0)."""
    if isinstance(spec, Surface):
        return spec
    if isinstance(spec, str):
        if spec not in SURFACES:
            raise ValueError(f"unknown surface {spec!r}; choose one of {sorted(SURFACES)} or a number mu_max")
        return SURFACES[spec]
    if is_mu_max(spec):
        return magic_formula_surface(float(spec), lambda_p0)
    raise ValueError(f"surface {spec!r} must be a library name or a number mu_max in {list(MU_MAX_RANGE)}")


@dataclass
class RoadBatch(BatchState):
    """Friction maps of a batch of environments, `RoadBatch.zeros(n, patches=K)`.

    base: (N, P) surface everywhere not covered by a patch; patch_start / patch_end: (N, K) [m];
    patch: (N, K, P). Patches with start ≥ end are empty. Rows are replaced in place on reset.
    `magic` / `burck`: whether any row uses a Magic Formula / Burckhardt curve (the whole batch).
    """

    base: np.ndarray = batch_field((N_SURFACE_PARAMS,))
    patch_start: np.ndarray = batch_field(("patches",))
    patch_end: np.ndarray = batch_field(("patches",))
    patch: np.ndarray = batch_field(("patches", N_SURFACE_PARAMS))
    magic: bool = shared_field(True)
    burck: bool = shared_field(True)

    def set_row(self, index: int, base: Surface, patches: Sequence[tuple[float, float, Surface]]) -> None:
        """Write one environment's map; unused patch slots become empty."""
        if len(patches) > self.patch_start.shape[1]:
            raise ValueError(f"friction map has {len(patches)} patches; this batch holds {self.patch_start.shape[1]}")
        self.base[index] = base.vector
        self.patch_start[index] = 0.0
        self.patch_end[index] = 0.0
        for k, (x_start, x_end, surface) in enumerate(patches):
            self.patch_start[index, k] = x_start
            self.patch_end[index, k] = x_end
            self.patch[index, k] = surface.vector

    def refresh_families(self) -> None:
        """Record which curve families the batch's surfaces use (call after writing rows)."""
        self.magic = bool(np.any(self.base[:, MF_D] != 0.0) or np.any(self.patch[..., MF_D] != 0.0))
        self.burck = bool(np.any(self.base[:, BK_C1] != 0.0) or np.any(self.patch[..., BK_C1] != 0.0))


def surface_at(road: RoadBatch, position: np.ndarray) -> np.ndarray:
    """Surface parameters under each wheel: position (N, W) [m] → (N, W, P)."""
    params = road.base[:, None, :]
    for k in range(road.patch_start.shape[1]):  # loop over patches, not environments
        inside = (position >= road.patch_start[:, k, None]) & (position < road.patch_end[:, k, None])
        params = np.where(inside[..., None], road.patch[:, None, k, :], params)
    if params.shape[1] != position.shape[1]:  # no patches: broadcast the base to every wheel
        params = np.repeat(params, position.shape[1], axis=1)
    return params


def friction_coefficient(
    slip: np.ndarray, surface: np.ndarray, magic: bool = True, burck: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Tire force coefficient μ(λ) = F_x/N and dμ/dλ on the given surfaces.

    `surface` is (..., P) as returned by `surface_at`. `magic` / `burck` skip a family that no
    surface in the batch uses (the result is the same, the cost is lower).
    """
    if magic:
        mu, dmu = magic_formula(slip, surface[..., MF_D], surface[..., MF_B], surface[..., MF_C], surface[..., MF_E])
        if not burck:
            return mu, dmu
    if burck:
        b, db = burckhardt(slip, surface[..., BK_C1], surface[..., BK_C2], surface[..., BK_C3])
        if not magic:
            return b, db
        return mu + b, dmu + db
    return np.zeros_like(slip), np.zeros_like(slip)


def magic_formula_vectors(mu_max: np.ndarray, lambda_p0: float, c: float = 1.65) -> np.ndarray:
    """Parameter vectors (..., P) of Magic Formula surfaces (E = 0) with peaks μmax at λp0.

    The batched form of `magic_formula_surface`: B depends only on λp0 and C, so only the
    amplitude varies with μmax.
    """
    mu_max = np.asarray(mu_max, dtype=np.float64)
    template = magic_formula_surface(1.0, lambda_p0, c).vector
    vectors = np.broadcast_to(template, mu_max.shape + (N_SURFACE_PARAMS,)).copy()
    vectors[..., MU_MAX] = mu_max
    vectors[..., MF_D] = mu_max
    return vectors


def road_from_segments(segments: np.ndarray, mu_default: np.ndarray, lambda_p0: float) -> RoadBatch:
    """A RoadBatch of Magic Formula surfaces from friction maps given as numbers.

    segments: (N, K, 3) rows (x_start, x_end, μmax), later rows overriding earlier ones, empty
    rows with x_start ≥ x_end; mu_default: (N,) μmax elsewhere.
    """
    segments = np.asarray(segments, dtype=np.float64)
    road = RoadBatch(
        base=magic_formula_vectors(mu_default, lambda_p0),
        patch_start=segments[..., 0].copy(),
        patch_end=segments[..., 1].copy(),
        patch=magic_formula_vectors(segments[..., 2], lambda_p0),
        magic=True,
        burck=False,
    )
    return road


def map_mu_max(segments: np.ndarray, mu_default: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """μmax of friction maps given as numbers at positions (N, W): the last segment of
    `segments` (N, K, 3) containing a position wins, `mu_default` (N,) elsewhere.

    The cheap form of `surface_at(road_from_segments(...), positions)[..., MU_MAX]` for previews.
    """
    start, end, mu = segments[:, None, :, 0], segments[:, None, :, 1], segments[:, None, :, 2]
    inside = (positions[..., None] >= start) & (positions[..., None] < end)
    last = inside.shape[-1] - 1 - np.argmax(inside[..., ::-1], axis=-1)
    found = np.take_along_axis(mu, last[..., None], axis=-1)[..., 0]
    return np.where(inside.any(axis=-1), found, mu_default[:, None])
