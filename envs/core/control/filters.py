"""Small batched signal filters shared by the environments' sensing features and the baselines."""

from __future__ import annotations

import numpy as np


class LeakyIntegrator:
    """Leaky integral of a signal per row (a velocity from an accelerometer, without drift):
    x ← e^(−dt/T)(x + u dt), i.e. an integrator with a high-pass corner at 1/(2πT)."""

    def __init__(self, dt: float, time_constant: float):
        self.dt, self.leak = dt, np.exp(-dt / time_constant)
        self.value = np.zeros(0)

    def reset(self, num_envs: int) -> None:
        self.value = np.zeros(num_envs)

    def clear(self, rows: np.ndarray) -> None:
        self.value[rows] = 0.0

    def update(self, signal: np.ndarray, rows: np.ndarray | slice = slice(None)) -> np.ndarray:
        """Integrate one sample of `signal` for rows `rows`; the new values of those rows."""
        self.value[rows] = self.leak * (self.value[rows] + signal * self.dt)
        return self.value[rows]
