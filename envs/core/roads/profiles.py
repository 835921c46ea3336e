"""Road height profiles and the LiDAR preview (docs/design.md#road-profiles-and-lidar-preview, Lee-thesis).

ISO 8608: displacement PSD G_d(n) = G_d(n0) (n/n0)^(−w), n0 = 0.1 cycle/m, w = 2. A profile is
a sum of harmonics with random phases, z(x) = Σ_k A_k cos(2π n_k x + φ_k), A_k = √(2 G_d(n_k) Δn),
on a uniform grid of spacing dx; with n_k = k Δn, Δn = 1/(M dx), the sum is an inverse real
FFT (one per profile). Speed bumps are cos² humps added to the profile. The tractor drives at
constant speed, so time follows from the distance.

The preview sensor is a 2D LiDAR (SICK TiM551: 15 Hz, 1°, 8 m) on the tractor's front looking
at the road ahead: modelled as road heights at fixed distances ahead of the front axle,
relative to the road height under the front axle (what the LiDAR, levelled by the body's
IMU and the suspension's deflection sensor, reports), plus white noise, refreshed at 15 Hz.

All arrays are batched over profiles (leading axis).
"""

from __future__ import annotations

import numpy as np

N0 = 0.1  # reference spatial frequency [cycle/m]
#: ISO 8608 class geometric means G_d(n0) [m³].
ISO_CLASSES = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6, "E": 4096e-6}


def iso8608_psd(n: np.ndarray, g0: np.ndarray, waviness: np.ndarray | float = 2.0) -> np.ndarray:
    """Displacement PSD G_d(n) [m³] at spatial frequencies n [cycle/m]."""
    return g0 * (n / N0) ** (-waviness)


def random_profiles(
    phases: np.ndarray, g0: np.ndarray, waviness: np.ndarray, dx: float, band: tuple[float, float]
) -> np.ndarray:
    """Profiles (R, M) on a grid of spacing dx from uniforms `phases` (R, M//2 + 1) in [0, 1),
    roughnesses g0 (R,) [m³] and wavinesses w (R,); only harmonics with n in `band`
    [cycle/m] are used."""
    count = 2 * (phases.shape[1] - 1)
    n = np.arange(phases.shape[1]) / (count * dx)
    used = (n >= band[0]) & (n <= band[1])
    amplitude = np.zeros(phases.shape)
    amplitude[:, used] = np.sqrt(2.0 * iso8608_psd(n[used], g0[:, None], waviness[:, None]) / (count * dx))
    # irfft(X)[m] = (2/M) Σ_k Re(X_k e^{2πikm/M}) for 0 < k < M/2: X_k = (M/2) A_k e^{iφ_k}.
    spectrum = 0.5 * count * amplitude * np.exp(2j * np.pi * phases)
    return np.fft.irfft(spectrum, n=count, axis=1)


def add_bumps(heights: np.ndarray, dx: float, centers: np.ndarray, height: np.ndarray, length: np.ndarray) -> None:
    """Add cos² speed bumps (in place) to profiles (R, M): centres, heights and lengths (R, B)
    [m]; a bump of zero height is absent."""
    x = np.arange(heights.shape[1]) * dx
    centers = np.where(height > 0, centers, 0.0)  # absent bumps may sit at −inf
    for k in range(centers.shape[1]):  # a few bumps: loop over bump slots, not environments
        offset = (x[None, :] - centers[:, k : k + 1]) / length[:, k : k + 1]
        hump = np.where(np.abs(offset) < 0.5, np.cos(np.pi * offset) ** 2, 0.0)
        heights += height[:, k : k + 1] * hump


def taper(heights: np.ndarray, dx: float, start: float, length: float) -> None:
    """Fade profiles in (in place): zero before `start`, a cosine ramp over `length` [m]. The
    tractor starts at rest on level ground, so its first metres carry no start transient."""
    x = np.arange(heights.shape[1]) * dx
    ramp = np.clip((x - start) / length, 0.0, 1.0)
    heights *= 0.5 - 0.5 * np.cos(np.pi * ramp)


def profile_at(heights: np.ndarray, dx: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Height [m] and slope dz/dx of profiles (R, M) at positions x (R, K) [m], linearly
    interpolated (positions beyond the grid read its last segment)."""
    last = heights.shape[1] - 2
    cell = np.clip((x / dx).astype(np.int64), 0, last)
    fraction = x / dx - cell
    left = np.take_along_axis(heights, cell, axis=1)
    right = np.take_along_axis(heights, cell + 1, axis=1)
    return left + (right - left) * fraction, (right - left) / dx


def preview_scan(heights: np.ndarray, dx: float, x_front: np.ndarray, distances: np.ndarray) -> np.ndarray:
    """Noise-free scan (R, P): road heights at `distances` (P,) ahead of the front axle at
    x_front (R,), relative to the road height under the front axle [m]."""
    points = x_front[:, None] + np.concatenate([[0.0], distances])[None, :]
    z, _ = profile_at(heights, dx, points)
    return z[:, 1:] - z[:, :1]


def bump_spans(centers: np.ndarray, height: np.ndarray, length: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(start, end) road positions (R, B) of each bump; absent bumps get an empty span at −inf."""
    present = height > 0
    start = np.where(present, centers - 0.5 * length, -np.inf)
    end = np.where(present, centers + 0.5 * length, -np.inf)
    return start, end
