"""Track geometry and lane coordinates (Cornering-v0), held against highway-env's lanes."""

from __future__ import annotations

import numpy as np
import pytest

from envs.core.roads.track import build_track, curvature_at, lane_coordinates, mu_at, segment_point
from envs.highway.track import highway_lanes, road_network

#: A straight, a left arc of 90° (R = 15 m), a straight, a right arc of 180° (R = 10 m).
LENGTHS = np.array([[20.0, 15.0 * np.pi / 2, 10.0, 10.0 * np.pi]])
CURVATURES = np.array([[0.0, 1 / 15.0, 0.0, -1 / 10.0]])
MUS = np.array([[1.0, 0.3, 0.8, 0.5]])


def test_segments_chain_end_to_start():
    track = build_track(LENGTHS, CURVATURES, MUS)
    x, y, h = segment_point(
        track.start_x[:, 1], track.start_y[:, 1], track.start_heading[:, 1], CURVATURES[:, 1], LENGTHS[:, 1]
    )
    assert (x[0], y[0], h[0]) == pytest.approx((35.0, 15.0, np.pi / 2))
    assert track.start_heading[0, 3] == pytest.approx(np.pi / 2)
    assert track.total_length[0] == pytest.approx(LENGTHS.sum())


def test_lane_coordinates_equal_highway_env_local_coordinates():
    """Points scattered over each of highway-env's lanes (built from our track by
    envs.highway.track) get our arc length and lateral offset equal to its local_coordinates."""
    track = build_track(LENGTHS, CURVATURES, MUS)
    lanes = highway_lanes(track)
    assert len(road_network(track).lanes_list()) == len(lanes) == 4
    rng = np.random.default_rng(0)
    offsets = np.concatenate([[0.0], np.cumsum(LENGTHS[0])[:-1]])
    for k, lane in enumerate(lanes):
        along = rng.uniform(0.05, 0.95, 40) * lane.length
        lateral = rng.uniform(-2.5, 2.5, 40)
        points = np.array([lane.position(a, b) for a, b in zip(along, lateral)])
        heading = np.array([lane.heading_at(a) for a in along]) + 0.1
        s, offset, error, segment = lane_coordinates(
            build_track(np.repeat(LENGTHS, 40, 0), np.repeat(CURVATURES, 40, 0), np.repeat(MUS, 40, 0)),
            points[:, 0],
            points[:, 1],
            heading,
        )
        expected = np.array([lane.local_coordinates(p) for p in points])
        np.testing.assert_array_equal(segment, k)
        np.testing.assert_allclose(s, offsets[k] + expected[:, 0], atol=1e-9)
        np.testing.assert_allclose(offset, expected[:, 1], atol=1e-9)
        np.testing.assert_allclose(error, 0.1, atol=1e-9)


def test_curvature_and_friction_preview_by_arc_length():
    track = build_track(LENGTHS, CURVATURES, MUS)
    s = np.array([[0.0, 19.9, 20.1, 45.0, 1e4]])
    np.testing.assert_allclose(curvature_at(track, s)[0], [0.0, 0.0, 1 / 15.0, 0.0, -0.1])
    np.testing.assert_allclose(mu_at(track, s)[0], [1.0, 1.0, 0.3, 0.8, 0.5])


def test_points_beyond_the_track_snap_to_its_ends():
    track = build_track(LENGTHS, CURVATURES, MUS)
    s, offset, _, segment = lane_coordinates(track, np.array([-3.0]), np.array([1.0]))
    assert segment[0] == 0 and s[0] == pytest.approx(-3.0) and offset[0] == pytest.approx(1.0)
