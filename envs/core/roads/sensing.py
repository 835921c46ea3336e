"""Road sensing from LiDAR preview scans (docs/design.md#road-sensing, Lee-thesis): RANSAC ground line,
road-roughness index and bump detection. Batched over scans (leading axis); shared by the
baselines and by the environment's optional sensing features.

Roughness index (thesis): fit a RANSAC line to the height profile, take the RMS of the
residuals, accumulate along travel. Here each scan's mean squared residual is accumulated
with a forgetting length L over the distance travelled between scans (V·Δt):
R² ← R² + (r² − R²)(1 − e^(−V Δt / L)). A line fit per scan makes the index blind to the
scan's offset and tilt (the body's heave and pitch), and RANSAC keeps a bump from tilting the
line.

Bump detection: the thesis thresholds the change of the mean scan distance between scans
within [thr1, thr2] (values not given). With 32 height samples and 3 mm noise that statistic's
noise (≈0.8 mm per scan) is as large as a 6 cm bump's contribution while it enters the
window, so the detector here thresholds the same kind of quantity on the RANSAC residuals
instead: the largest moving average of the residuals over a bump-sized span, accepted within
[thr1, thr2] (below thr1: roughness and noise; above thr2: an obstacle, not a bump) and only
at an interior local maximum of the window (a bump still entering or leaving is not yet
located). The distance d of the bump's crest gives the time to reach it, t = d/V.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Forgetting length of the roughness index [m] [assumed: the thesis' accumulation length is not given].
ROUGHNESS_LENGTH = 5.0
#: Fixed RANSAC hypotheses (pairs of sample indices) per scan length: deterministic, so the
#: same scan always gives the same line.
_PAIRS: dict[int, np.ndarray] = {}


def _hypotheses(points: int, count: int = 24) -> np.ndarray:
    if points not in _PAIRS:
        generator = np.random.default_rng(points)
        first = generator.integers(0, points, count)
        second = (first + generator.integers(1, points, count)) % points
        _PAIRS[points] = np.stack([first, second], axis=1)
    return _PAIRS[points]


def ransac_line(
    distances: np.ndarray, heights: np.ndarray, inlier_threshold: float = 0.01
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Robust ground line h ≈ offset + slope·d of scans `heights` (R, P) at `distances` (P,).

    24 fixed two-point hypotheses; the one with the most inliers (|residual| < threshold
    [m]) wins and is refitted by least squares on its inliers. Returns (slope, offset) (R,)
    and the inlier mask (R, P)."""
    pairs = _hypotheses(distances.size)
    d0, d1 = distances[pairs[:, 0]], distances[pairs[:, 1]]
    h0, h1 = heights[:, pairs[:, 0]], heights[:, pairs[:, 1]]
    slope = (h1 - h0) / (d1 - d0)
    offset = h0 - slope * d0
    residual = heights[:, None, :] - (offset[..., None] + slope[..., None] * distances)
    best = np.argmax((np.abs(residual) < inlier_threshold).sum(axis=2), axis=1)
    rows = np.arange(heights.shape[0])
    inliers = np.abs(residual[rows, best]) < inlier_threshold
    inliers |= inliers.sum(axis=1, keepdims=True) < 2  # degenerate hypothesis: fit all points
    weight = inliers.astype(np.float64)
    count = weight.sum(axis=1)
    mean_d = (weight * distances).sum(axis=1) / count
    mean_h = (weight * heights).sum(axis=1) / count
    spread = (weight * (distances - mean_d[:, None]) ** 2).sum(axis=1)
    fit_slope = (weight * (distances - mean_d[:, None]) * (heights - mean_h[:, None])).sum(axis=1) / spread
    return fit_slope, mean_h - fit_slope * mean_d, inliers


def line_residuals(distances: np.ndarray, heights: np.ndarray, inlier_threshold: float = 0.01) -> np.ndarray:
    """Heights (R, P) above the scan's RANSAC ground line [m]."""
    slope, offset, _ = ransac_line(distances, heights, inlier_threshold)
    return heights - (offset[:, None] + slope[:, None] * distances)


def scan_roughness(distances: np.ndarray, heights: np.ndarray, inlier_threshold: float = 0.01) -> np.ndarray:
    """RMS of the residuals about the RANSAC line, per scan (R,) [m]."""
    return np.sqrt(np.mean(line_residuals(distances, heights, inlier_threshold) ** 2, axis=1))


def accumulate_roughness(index_sq: np.ndarray, scan_sq: np.ndarray, travel: np.ndarray, length: float) -> np.ndarray:
    """Roughness index update along travel: the new R² from R² (R,), the new scan's mean
    squared residual (R,) and the distance travelled since the last scan (R,) [m]."""
    return index_sq + (scan_sq - index_sq) * (1.0 - np.exp(-travel / length))


class RoughnessIndex:
    """Batched roughness index of a stream of scans (rows are environments).

    The LiDAR's noise adds σ²(P − 2)/P to a line fit's mean squared residual (two fitted
    parameters): it is removed, so the index measures the road, not the sensor. A single
    scan's debiased value may be negative; their accumulation is clipped only when read."""

    def __init__(self, distances: np.ndarray, length: float, noise_std: float):
        self.distances, self.length = distances, length
        self.noise_sq = noise_std**2 * (distances.size - 2) / distances.size
        self.index_sq = np.zeros(0)

    def reset(self, num_envs: int) -> None:
        self.index_sq = np.full(num_envs, np.nan)

    def clear(self, rows: np.ndarray) -> None:
        self.index_sq[rows] = np.nan

    def update(self, rows: np.ndarray, scans: np.ndarray, travel: np.ndarray) -> None:
        """New scans (len(rows), P) of rows `rows`, `travel` [m] since their previous scans."""
        scan_sq = scan_roughness(self.distances, scans) ** 2 - self.noise_sq
        previous = self.index_sq[rows]
        updated = accumulate_roughness(previous, scan_sq, travel, self.length)
        self.index_sq[rows] = np.where(np.isnan(previous), scan_sq, updated)

    @property
    def index(self) -> np.ndarray:
        """Roughness index R [m] (NaN before the first scan)."""
        return np.sqrt(np.maximum(self.index_sq, 0.0))


def moving_average(values: np.ndarray, width: int) -> np.ndarray:
    """Centred moving average over `width` samples along axis 1 (shorter at the ends)."""
    points = values.shape[1]
    padded = np.concatenate([np.zeros((values.shape[0], 1)), np.cumsum(values, axis=1)], axis=1)
    low = np.clip(np.arange(points) - (width - 1) // 2, 0, points)
    high = np.clip(np.arange(points) + width // 2 + 1, 0, points)
    return (padded[:, high] - padded[:, low]) / (high - low)


@dataclass(frozen=True)
class BumpDetector:
    """Bump detection thresholds [m] and the smoothing span [m] [assumed: not in the thesis]."""

    threshold_low: float = 0.02
    threshold_high: float = 0.20
    span: float = 0.3
    inlier_threshold: float = 0.01

    def detect(self, distances: np.ndarray, heights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(bump seen (R,) bool, distance of its crest ahead of the front axle (R,) [m], NaN if none)."""
        if distances.size < 3:  # no interior sample: a crest cannot be located
            return np.zeros(heights.shape[0], dtype=bool), np.full(heights.shape[0], np.nan)
        residual = line_residuals(distances, heights, self.inlier_threshold)
        spacing = (distances[-1] - distances[0]) / (distances.size - 1)
        width = max(int(round(self.span / spacing)), 1)
        smooth = moving_average(residual, width)
        # A crest is an interior local maximum: at the window's ends a bump may still be
        # entering or leaving, and is not yet located.
        inner = smooth[:, 1:-1]
        local = (inner >= smooth[:, :-2]) & (inner >= smooth[:, 2:])
        peak = 1 + np.argmax(np.where(local, inner, -np.inf), axis=1)
        value = np.where(local.any(axis=1), smooth[np.arange(heights.shape[0]), peak], 0.0)
        seen = (value >= self.threshold_low) & (value <= self.threshold_high)
        return seen, np.where(seen, distances[peak], np.nan)
