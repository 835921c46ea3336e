"""ISO 8608 profiles, bumps and the preview scan (docs/design.md#road-profiles-and-lidar-preview)."""

from __future__ import annotations

import numpy as np
import pytest

from envs.core import rng
from envs.core.roads.profiles import (
    ISO_CLASSES,
    add_bumps,
    bump_spans,
    iso8608_psd,
    preview_scan,
    profile_at,
    random_profiles,
    taper,
)

DX = 0.05
BAND = (0.01, 5.0)


def profiles(count: int, points: int, g0: float, waviness: float = 2.0) -> np.ndarray:
    _, phases = rng.uniform(rng.seed_states(np.arange(count)), points // 2 + 1)
    return random_profiles(phases, np.full(count, g0), np.full(count, waviness), DX, BAND)


@pytest.mark.parametrize("waviness", [2.0, 3.0])
def test_profile_psd_matches_iso_8608(waviness):
    """The one-sided periodogram, averaged over profiles and octave bands, is G_d(n)."""
    points, g0 = 4096, ISO_CLASSES["B"]
    z = profiles(64, points, g0, waviness)
    spectrum = np.fft.rfft(z, axis=1)
    n = np.fft.rfftfreq(points, DX)
    psd = 2.0 * np.abs(spectrum) ** 2 * DX / points
    for low in (0.05, 0.2, 0.8, 2.0):
        band = (n >= low) & (n < 2 * low)
        assert psd[:, band].mean() == pytest.approx(iso8608_psd(n[band], g0, waviness).mean(), rel=0.1)


def test_profile_variance_is_the_integrated_psd():
    points, g0 = 4096, ISO_CLASSES["C"]
    z = profiles(256, points, g0)
    n = np.arange(points // 2 + 1) / (points * DX)
    used = (n >= BAND[0]) & (n <= BAND[1])
    expected = np.sum(iso8608_psd(n[used], g0)) / (points * DX)
    assert z.var(axis=1).mean() == pytest.approx(expected, rel=0.02)  # random phases: exact per profile
    assert z.var(axis=1).std() / expected < 1e-9


def test_bumps_are_cos_squared_humps():
    heights = np.zeros((1, 400))
    add_bumps(heights, DX, np.array([[10.0, -np.inf]]), np.array([[0.06, 0.0]]), np.array([[0.6, 0.6]]))
    x = np.arange(400) * DX
    assert heights.max() == pytest.approx(0.06)
    assert x[np.argmax(heights)] == pytest.approx(10.0)
    assert np.all(heights[0, np.abs(x - 10.0) >= 0.3] == 0.0)
    start, end = bump_spans(np.array([[10.0, 5.0]]), np.array([[0.06, 0.0]]), np.array([[0.6, 0.6]]))
    assert (start[0, 0], end[0, 0]) == pytest.approx((9.7, 10.3))
    assert start[0, 1] == -np.inf


def test_taper_fades_the_profile_in():
    heights = np.ones((1, 200))
    taper(heights, DX, 2.0, 2.0)
    x = np.arange(200) * DX
    assert np.all(heights[0, x <= 2.0] == 0.0)
    assert np.all(heights[0, x >= 4.0] == 1.0)
    assert np.all(np.diff(heights[0]) >= 0.0)


def test_profile_at_interpolates_linearly():
    heights = (0.3 * np.arange(100) * DX + 0.1)[None, :]
    z, slope = profile_at(heights, DX, np.array([[0.123, 2.5, 4.01]]))
    assert z[0] == pytest.approx(0.1 + 0.3 * np.array([0.123, 2.5, 4.01]))
    assert slope[0] == pytest.approx([0.3, 0.3, 0.3])


def test_preview_scan_is_relative_to_the_road_under_the_front_axle():
    heights = (0.3 * np.arange(400) * DX + 0.1)[None, :]
    distances = np.array([0.5, 1.0, 5.0])
    scan = preview_scan(heights, DX, np.array([3.0]), distances)
    assert scan[0] == pytest.approx(0.3 * distances)
