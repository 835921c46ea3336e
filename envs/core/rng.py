"""Batched counter-based random numbers (splitmix64), one stream per environment.

Gymnasium's vector convention is that sub-env i reset with seed s behaves like a single env
reset with seed s + i. Keeping one numpy Generator per sub-env would need a Python loop over
environments on every noisy step; instead every environment owns a 64-bit splitmix64 state
and all states advance together in vectorised uint64 arithmetic (wrap-around is intended).
A batch of one and row i of a batch of N therefore draw identical numbers.
"""

from __future__ import annotations

import numpy as np

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_TO_UNIT = 1.0 / float(1 << 53)


def _mix(z: np.ndarray) -> np.ndarray:
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    return z ^ (z >> np.uint64(31))


def seed_states(seeds: np.ndarray) -> np.ndarray:
    """Initial stream states from integer seeds (any int ≥ 0), shape (N,) uint64."""
    with np.errstate(over="ignore"):
        return _mix(np.asarray(seeds, dtype=np.uint64) + _GOLDEN)


def uniform(states: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """`count` uniforms in [0, 1) per stream: returns (new states (N,), samples (N, count))."""
    with np.errstate(over="ignore"):
        steps = states[:, None] + _GOLDEN * np.arange(1, count + 1, dtype=np.uint64)
        samples = (_mix(steps) >> np.uint64(11)).astype(np.float64) * _TO_UNIT
        return states + _GOLDEN * np.uint64(count), samples


def normal(states: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """`count` standard normals per stream (Box–Muller on 2·⌈count/2⌉ uniforms)."""
    pairs = (count + 1) // 2
    states, u = uniform(states, 2 * pairs)
    radius = np.sqrt(-2.0 * np.log1p(-u[:, :pairs]))
    angle = 2.0 * np.pi * u[:, pairs:]
    z = np.concatenate([radius * np.cos(angle), radius * np.sin(angle)], axis=1)
    return states, z[:, :count]


def draw(bounds: tuple[float, float], u: np.ndarray) -> np.ndarray:
    """Uniform draws u ∈ [0, 1) mapped to [low, high] (a scenario keyword's (lo, hi) range)."""
    low, high = bounds
    return low + (high - low) * u
