"""RANSAC ground line, roughness index and bump detection (Lee-thesis; docs/design.md#road-sensing),
including Table 8's detection accuracy."""

from __future__ import annotations

import numpy as np
import pytest

from envs.core.roads.sensing import BumpDetector, accumulate_roughness, moving_average, ransac_line, scan_roughness
from tools.bump_detection import detection_run

DISTANCES = np.linspace(0.5, 5.0, 32)


def bump(center: float, height: float = 0.06, length: float = 0.6) -> np.ndarray:
    offset = (DISTANCES - center) / length
    return np.where(np.abs(offset) < 0.5, height * np.cos(np.pi * offset) ** 2, 0.0)


def test_ransac_ignores_a_bump_that_least_squares_would_follow():
    line = 0.02 + 0.01 * DISTANCES
    scan = (line + bump(3.0, 0.08))[None, :]
    slope, offset, inliers = ransac_line(DISTANCES, scan)
    # The bump's flanks within the 1 cm inlier band still count: a small, bounded pull.
    assert slope[0] == pytest.approx(0.01, abs=1e-4)
    assert offset[0] == pytest.approx(0.02, abs=1e-3)
    assert not inliers[0, np.argmax(bump(3.0))]
    least_squares = np.polyfit(DISTANCES, scan[0], 1)
    assert abs(least_squares[0] - 0.01) > 10 * abs(slope[0] - 0.01)


def test_scan_roughness_of_noise_is_its_std_less_two_fitted_parameters():
    rng = np.random.default_rng(0)
    scans = 0.003 * rng.standard_normal((4000, DISTANCES.size)) + 0.05 * DISTANCES
    mean_square = np.mean(scan_roughness(DISTANCES, scans) ** 2)
    assert mean_square == pytest.approx(0.003**2 * (DISTANCES.size - 2) / DISTANCES.size, rel=0.03)


def test_accumulated_roughness_forgets_over_its_length():
    index = np.zeros(1)
    for _ in range(200):
        index = accumulate_roughness(index, np.ones(1), np.full(1, 0.1), 5.0)
    assert index[0] == pytest.approx(1.0 - np.exp(-20.0 / 5.0))


def test_moving_average_is_centred_and_shortened_at_the_ends():
    values = np.arange(6.0)[None, :]
    assert moving_average(values, 3)[0] == pytest.approx([0.5, 1, 2, 3, 4, 4.5])


def test_detector_locates_a_bump_crest_and_ignores_flat_noisy_ground():
    detector = BumpDetector()
    rng = np.random.default_rng(1)
    noise = 0.003 * rng.standard_normal((500, DISTANCES.size))
    seen, crest = detector.detect(DISTANCES, noise)
    assert not seen.any()
    centers = rng.uniform(DISTANCES[1], DISTANCES[-2], 500)
    scans = np.stack([bump(c) for c in centers]) + noise
    seen, crest = detector.detect(DISTANCES, scans)
    assert seen.mean() > 0.99
    # The crest is reported at a sample: half a spacing of rounding, plus noise moving the
    # smoothed maximum by at most one more sample.
    spacing = DISTANCES[1] - DISTANCES[0]
    assert np.nanmax(np.abs(crest - centers)[seen]) <= 1.5 * spacing


def test_detector_does_not_locate_a_bump_still_entering_the_window():
    detector = BumpDetector()
    seen, _ = detector.detect(DISTANCES, bump(DISTANCES[-1] + 0.15)[None, :])
    assert not seen[0]


def test_detector_rejects_obstacles_above_the_upper_threshold():
    seen, _ = BumpDetector().detect(DISTANCES, bump(3.0, height=0.4)[None, :])
    assert not seen[0]


def test_detector_on_scans_without_an_interior_sample_sees_no_bump():
    """Two samples per scan (preview_points=2): no crest can be located (an argmax over the
    empty interior once raised)."""
    distances = np.array([0.5, 5.0])
    seen, crest = BumpDetector().detect(distances, np.array([[0.0, 0.1], [0.05, 0.0]]))
    assert not seen.any() and np.isnan(crest).all()


@pytest.mark.parametrize("speed_kmh", [3.0, 5.0, 10.0])
def test_table8_bump_detection_accuracy(speed_kmh):
    """Lee-thesis Table 8: accuracy 99.49 / 99.56 / 99.59 % at 3 / 5 / 10 km/h, no missed
    bump. Here: ≥ 99 % of scans classified right, every bump seen before the axle reached it."""
    result = detection_run(speed_kmh, episodes=8, seed=0)
    assert result["bumps"] >= 16
    assert result["accuracy_pct"] >= 99.0
    assert result["missed"] == 0
