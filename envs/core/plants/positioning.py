"""Move-and-dwell position references for the stick-slip plant (docs/design.md#positioning-references,
Jeon-2000 eq. 36).

A reference is a sum of moves. Each move (t_start, duration D, length L) follows the paper's
sinusoidal-acceleration (cycloidal) profile: with s = (t − t_start)/D ∈ [0, 1],

    ẍ_d = (2π L / D²) sin(2π s),  ẋ_d = (L/D)(1 − cos 2π s),  x_d = L (s − sin(2π s)/(2π)),

so velocity and acceleration start and end at zero. Between moves the reference dwells. The
paper's reference (eq. 36, T = 16 s) is four such moves of D = T/8 = 2 s and peak
acceleration 10 m/s² (L = 10 D²/(2π) = 6.37 m, peak speed 6.37 m/s), forward, back, back,
forward, each followed by a 2-s dwell ([assumed sign]).
"""

from __future__ import annotations

import numpy as np

#: Columns of a move table (N, K, 3).
START, DURATION, LENGTH = range(3)


def paper_moves(period: float = 16.0, peak_accel: float = 10.0) -> np.ndarray:
    """The eq. 36 reference as a (4, 3) move table."""
    duration = period / 8.0
    length = peak_accel * duration**2 / (2.0 * np.pi)
    starts = np.array([0.0, 2.0, 4.0, 6.0]) * duration
    return np.stack([starts, np.full(4, duration), length * np.array([1.0, -1.0, -1.0, 1.0])], axis=1)


def reference(moves: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(x_d, ẋ_d, ẍ_d, moving) at times t (N,) for move tables (N, K, 3).

    `moving` is True while any move is under way (False: a dwell). Moves with zero length are
    padding.
    """
    duration = moves[..., DURATION]
    length = moves[..., LENGTH]
    s = (t[:, None] - moves[..., START]) / duration
    inside = (s > 0.0) & (s < 1.0) & (length != 0.0)
    s = np.clip(s, 0.0, 1.0)
    angle = 2.0 * np.pi * s
    position = np.add.reduce(length * (s - np.sin(angle) / (2.0 * np.pi)), axis=1)
    velocity = np.add.reduce(np.where(inside, length / duration * (1.0 - np.cos(angle)), 0.0), axis=1)
    accel = np.add.reduce(np.where(inside, 2.0 * np.pi * length / duration**2 * np.sin(angle), 0.0), axis=1)
    return position, velocity, accel, inside.any(axis=1)
