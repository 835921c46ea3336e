"""Tracks of straight and constant-radius arc segments with a friction value per segment, and
vectorised lane coordinates on them (Cornering-v0; docs/design.md#track-and-cornering-limit).

A track is a chain of segments, each given by its length and signed curvature κ (0 for a
straight, +1/R turning left, −1/R turning right; arcs of at most 180°: split longer ones)
and its μmax. Geometry per row (the leading
axis, so every environment may drive its own track): start point, start heading and
cumulative arc length of each segment. Coordinates are world x, y with headings measured
counter-clockwise from x; the lateral offset is positive to the left of the lane's heading
(highway-env's convention: its `local_coordinates` rotate the heading by +90°).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs.core.batch import BatchState, batch_field

#: Tolerance [m] by which a point may lie beyond a segment's ends and still belong to it.
END_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Track(BatchState):
    """Segments of a batch of tracks: arrays (N, S). Unused trailing segments have zero length.
    `take(index)` gives rows `index` (a copy), `assign(index, rows)` writes rows."""

    length: np.ndarray = batch_field(("segments",))
    curvature: np.ndarray = batch_field(("segments",))
    mu_max: np.ndarray = batch_field(("segments",))
    start_x: np.ndarray = batch_field(("segments",))
    start_y: np.ndarray = batch_field(("segments",))
    start_heading: np.ndarray = batch_field(("segments",))
    start_s: np.ndarray = batch_field(("segments",))

    @property
    def total_length(self) -> np.ndarray:
        return (self.start_s + self.length)[:, -1]


def build_track(
    length: np.ndarray,
    curvature: np.ndarray,
    mu_max: np.ndarray,
    x0: np.ndarray | float = 0.0,
    y0: np.ndarray | float = 0.0,
    heading0: np.ndarray | float = 0.0,
) -> Track:
    """Chain segments (N, S) from a start pose: each segment starts where the previous ends."""
    length = np.asarray(length, dtype=np.float64)
    curvature = np.asarray(curvature, dtype=np.float64)
    n, count = length.shape
    start_x, start_y, start_heading = (np.zeros((n, count)) for _ in range(3))
    x = np.broadcast_to(np.asarray(x0, dtype=np.float64), (n,)).copy()
    y = np.broadcast_to(np.asarray(y0, dtype=np.float64), (n,)).copy()
    heading = np.broadcast_to(np.asarray(heading0, dtype=np.float64), (n,)).copy()
    for k in range(count):  # a handful of segments: loop over segments, not environments
        start_x[:, k], start_y[:, k], start_heading[:, k] = x, y, heading
        x, y, heading = segment_point(x, y, heading, curvature[:, k], length[:, k])
    start_s = np.concatenate([np.zeros((n, 1)), np.cumsum(length, axis=1)[:, :-1]], axis=1)
    return Track(length, curvature, np.asarray(mu_max, dtype=np.float64), start_x, start_y, start_heading, start_s)


def segment_point(
    x: np.ndarray, y: np.ndarray, heading: np.ndarray, curvature: np.ndarray, along: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose reached after `along` metres on a segment of `curvature` from (x, y, heading)."""
    turned = curvature * along
    straight = np.abs(turned) < 1e-12
    safe = np.where(straight, 1.0, curvature)
    # Chord of the arc: (sin(h + κs) − sin h)/κ, (cos h − cos(h + κs))/κ; a line when κ = 0.
    dx = np.where(straight, along * np.cos(heading), (np.sin(heading + turned) - np.sin(heading)) / safe)
    dy = np.where(straight, along * np.sin(heading), (np.cos(heading) - np.cos(heading + turned)) / safe)
    return x + dx, y + dy, heading + turned


def _segment_coordinates(track: Track, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(along, lateral) of points (N,) in every segment's local frame: (N, S) each."""
    px, py = x[:, None] - track.start_x, y[:, None] - track.start_y
    cos_h, sin_h = np.cos(track.start_heading), np.sin(track.start_heading)
    along_line = px * cos_h + py * sin_h
    lateral_line = -px * sin_h + py * cos_h
    kappa = track.curvature
    curved = np.abs(kappa) > 1e-12
    radius = np.where(curved, 1.0 / np.where(curved, kappa, 1.0), 0.0)  # signed: + centre on the left
    # Relative to the centre, at (0, radius) in the segment's start frame.
    cx, cy = along_line, lateral_line - radius
    distance = np.hypot(cx, cy)
    angle = np.arctan2(cx, -cy * np.sign(radius))  # swept angle from the start, |angle| ≤ π
    along_arc = np.abs(radius) * angle
    lateral_arc = np.sign(radius) * (np.abs(radius) - distance)
    return np.where(curved, along_arc, along_line), np.where(curved, lateral_arc, lateral_line)


def lane_coordinates(
    track: Track, x: np.ndarray, y: np.ndarray, heading: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(arc length s, lateral offset, heading error, segment index) of points (N,) on their
    tracks: the segment holding the point's projection that is nearest laterally. heading
    error = heading − lane heading, wrapped to (−π, π] (0 where heading is None)."""
    along, lateral = _segment_coordinates(track, x, y)
    inside = (along >= -END_TOLERANCE) & (along <= track.length + END_TOLERANCE) & (track.length > 0)
    score = np.where(inside, np.abs(lateral), np.inf)
    # Beyond both ends of every segment (before the start, after the finish): the nearest end.
    outside = ~inside.any(axis=1)
    ends = np.where(along < 0, -along, along - track.length) + np.where(track.length > 0, 0.0, np.inf)
    score[outside] = ends[outside]
    segment = np.argmin(score, axis=1)
    rows = np.arange(x.shape[0])
    s = track.start_s[rows, segment] + along[rows, segment]
    offset = lateral[rows, segment]
    lane_heading = track.start_heading[rows, segment] + track.curvature[rows, segment] * along[rows, segment]
    error = np.zeros_like(s) if heading is None else np.angle(np.exp(1j * (heading - lane_heading)))
    return s, offset, error, segment


def _segment_at(track: Track, s: np.ndarray) -> np.ndarray:
    """Index (N, K) of the segment holding arc length s (N, K); clamped to the track."""
    ends = track.start_s + track.length
    index = (s[:, :, None] >= ends[:, None, :]).sum(axis=2)
    used = (track.length > 0).sum(axis=1)
    return np.minimum(index, used[:, None] - 1)


def curvature_at(track: Track, s: np.ndarray) -> np.ndarray:
    """Lane curvature [1/m] at arc lengths s (N, K): the preview an observation holds."""
    return np.take_along_axis(track.curvature, _segment_at(track, s), axis=1)


def mu_at(track: Track, s: np.ndarray) -> np.ndarray:
    """Segment μmax at arc lengths s (N, K)."""
    return np.take_along_axis(track.mu_max, _segment_at(track, s), axis=1)
