"""The leaderboard's statistics against values computed by hand on small arrays."""

import numpy as np
import pytest

from agents.statistics import bootstrap_interval, improvement_interval, iqm, probability_of_improvement


def test_iqm_is_the_mean_of_the_middle_half():
    # 8 values: the lowest and highest two are trimmed, the middle four are 3, 4, 5, 6
    assert iqm(np.array([[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 100.0]])) == pytest.approx(4.5)


def test_probability_of_improvement_compares_on_the_same_episodes_with_ties_as_halves():
    x = np.array([[1.0, 2.0, 3.0], [0.0, 2.0, 4.0]])
    y = np.array([[0.5, 2.0, 5.0]])
    # run 0: win, tie, loss → 1.5; run 1: loss, tie, loss → 0.5; over 6 pairs
    assert probability_of_improvement(x, y) == pytest.approx(2.0 / 6.0)
    assert probability_of_improvement(y, y) == 0.5
    with pytest.raises(ValueError, match="share their episodes"):
        probability_of_improvement(x, y[:, :2])


def test_intervals_contain_the_value_and_shrink_with_more_episodes():
    rng = np.random.default_rng(1)
    small, large = rng.normal(0.3, 0.1, (3, 16)), rng.normal(0.3, 0.1, (3, 1024))
    a, b = bootstrap_interval(small), bootstrap_interval(large)
    assert a.low < a.value < a.high and b.low < b.value < b.high
    assert (b.high - b.low) < 0.5 * (a.high - a.low)
    # The mean of N(0.3, 0.1) over 3 runs × 1024 episodes. Resampling episodes alone would give a
    # half-width of 1.96·0.1/√3072 ≈ 0.0035; resampling the 3 runs adds the spread of their means
    # (σ²/E each, as much again in expectation, but estimated from 3 runs): between 1× and about 2×.
    episodes_only = 1.96 * 0.1 / np.sqrt(3072)
    for half in (b.value - b.low, b.high - b.value):
        assert episodes_only < half < 2.2 * episodes_only


def test_a_single_run_is_resampled_over_episodes_and_constant_scores_have_no_spread():
    baseline = bootstrap_interval(np.arange(10.0)[None, :])
    assert baseline.low < 4.5 < baseline.high and baseline.value == 4.5
    flat = bootstrap_interval(np.full((3, 5), 0.7), "iqm")
    assert flat.low == flat.value == flat.high == pytest.approx(0.7)
    sure = improvement_interval(np.ones((3, 8)), np.zeros((1, 8)))
    assert sure.value == sure.low == sure.high == 1.0
