"""Aggregate statistics of normalized scores over training runs × episodes (docs/leaderboard.md).

A controller's scores on one test set are a (runs, episodes) matrix: one row per training seed of
a learned agent (one row for a baseline), one column per episode, the same episodes for every
controller. Following Agarwal et al. (2021, "Deep RL at the edge of the statistical precipice"),
we report the mean and the interquartile mean (IQM, `scipy.stats.trim_mean` at 25 %) with 95 %
bootstrap intervals, and the probability of improvement P(X > Y) of one controller over another.

The intervals are scipy's (`scipy.stats.bootstrap`, percentile method): runs and episodes are
resampled independently (two samples, not paired), so the interval covers both the spread over
training seeds and over episodes. P(X > Y) compares the two controllers on the same episodes
(ties count one half), and its bootstrap resamples X's runs and the shared episodes. rliable
computes the same quantities but its last release imports only with pandas < 3 and arch 7.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

#: Bootstrap resamples per interval: 2000 keeps a leaderboard report in seconds; the interval ends
#: move by about 0.01 of their width between reruns with another random state.
RESAMPLES = 2000
CONFIDENCE = 0.95


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50 % of all scores."""
    return float(stats.trim_mean(np.ravel(scores), 0.25))


def mean(scores: np.ndarray) -> float:
    return float(np.mean(scores))


@dataclass(frozen=True)
class Interval:
    value: float
    low: float
    high: float


def _matrix(scores: np.ndarray) -> np.ndarray:
    scores = np.asarray(scores, dtype=np.float64)
    if scores.ndim == 1:
        scores = scores[None, :]
    if scores.ndim != 2 or scores.size == 0:
        raise ValueError(f"scores must be a non-empty (runs, episodes) matrix, got shape {scores.shape}")
    return scores


def bootstrap_interval(scores: np.ndarray, statistic: str = "mean", seed: int = 0) -> Interval:
    """The statistic ("mean" or "iqm") of a (runs, episodes) score matrix with its 95 % interval,
    runs and episodes resampled independently."""
    matrix = _matrix(scores)
    function = {"mean": mean, "iqm": iqm}[statistic]
    value = function(matrix)
    return _bootstrap(matrix.shape, lambda runs, episodes: function(matrix[np.ix_(runs, episodes)]), value, seed)


def _bootstrap(shape: tuple[int, int], statistic, value: float, seed: int) -> Interval:
    """scipy's percentile bootstrap of statistic(run_index, episode_index) over a (runs, episodes) shape,
    runs and episodes resampled independently; a single run (a baseline) or episode is kept fixed
    (scipy resamples samples of two or more)."""
    n_runs, n_episodes = shape
    if n_runs < 2 and n_episodes < 2:
        return Interval(value, value, value)
    samples, fixed = [], {}
    for name, n in (("runs", n_runs), ("episodes", n_episodes)):
        if n >= 2:
            samples.append((name, np.arange(n)))
        else:
            fixed[name] = np.zeros(1, dtype=int)

    def resampled(*indices: np.ndarray) -> float:
        chosen = {**fixed, **{name: index.astype(int) for (name, _), index in zip(samples, indices)}}
        return statistic(chosen["runs"], chosen["episodes"])

    result = stats.bootstrap(
        tuple(sample for _, sample in samples),
        resampled,
        paired=False,
        vectorized=False,
        n_resamples=RESAMPLES,
        confidence_level=CONFIDENCE,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    low, high = result.confidence_interval
    return Interval(value, float(low), float(high))


def probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y) on shared episodes: x (runs_x, E), y (runs_y, E); every run of x against every run of
    y on the same episode, ties counting one half."""
    x, y = _matrix(x), _matrix(y)
    if x.shape[1] != y.shape[1]:
        raise ValueError(f"x and y must share their episodes: {x.shape[1]} != {y.shape[1]} columns")
    diff = x[:, None, :] - y[None, :, :]
    return float(np.mean((diff > 0) + 0.5 * (diff == 0)))


def improvement_interval(x: np.ndarray, y: np.ndarray, seed: int = 0) -> Interval:
    """P(X > Y) with its 95 % interval, X's runs and the shared episodes resampled."""
    x, y = _matrix(x), _matrix(y)
    value = probability_of_improvement(x, y)
    return _bootstrap(
        x.shape,
        lambda runs, episodes: probability_of_improvement(x[np.ix_(runs, episodes)], y[:, episodes]),
        value,
        seed,
    )
