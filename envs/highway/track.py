"""A chassis-gym track as a highway-env road network (Cornering-v0): one `StraightLane` or
`CircularLane` per segment, chained node to node ("s0" → "s1" → …).

highway-env's frame is ours (x, y; it draws y downwards); its `clockwise` arcs sweep with
increasing phase, i.e. counter-clockwise (a left turn) in our x-y frame, and its lateral
coordinate is positive to the left of the heading in that frame, like `envs.core.roads.track`.
"""

from __future__ import annotations

import numpy as np
from highway_env.road.lane import AbstractLane, CircularLane, LineType, StraightLane
from highway_env.road.road import RoadNetwork

from envs.core.roads.track import Track

#: Lane width drawn by highway-env [m].
LANE_WIDTH = 8.0


def highway_lanes(track: Track, row: int = 0, width: float = LANE_WIDTH) -> list[AbstractLane]:
    """The lanes of track row `row`, one per used segment, in order."""
    lanes: list[AbstractLane] = []
    lines = (LineType.CONTINUOUS, LineType.CONTINUOUS)
    for k in np.flatnonzero(track.length[row] > 0):
        x, y, h = track.start_x[row, k], track.start_y[row, k], track.start_heading[row, k]
        kappa, length = track.curvature[row, k], track.length[row, k]
        if abs(kappa) < 1e-12:
            end = np.array([x + length * np.cos(h), y + length * np.sin(h)])
            lanes.append(StraightLane(np.array([x, y]), end, width=width, line_types=lines))
            continue
        radius, left = 1.0 / abs(kappa), kappa > 0
        normal = np.array([-np.sin(h), np.cos(h)]) * (1.0 if left else -1.0)
        center = np.array([x, y]) + radius * normal
        start_phase = float(np.arctan2(y - center[1], x - center[0]))
        sweep = length / radius * (1.0 if left else -1.0)
        lanes.append(
            CircularLane(
                center, radius, start_phase, start_phase + sweep, clockwise=bool(left), width=width, line_types=lines
            )
        )
    return lanes


def road_network(track: Track, row: int = 0, width: float = LANE_WIDTH) -> RoadNetwork:
    """highway-env RoadNetwork of track row `row`: nodes s0, s1, …, one lane per segment."""
    network = RoadNetwork()
    for k, lane in enumerate(highway_lanes(track, row, width)):
        network.add_lane(f"s{k}", f"s{k + 1}", lane)
    return network
