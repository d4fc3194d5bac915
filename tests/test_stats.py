"""The report's statistics on data whose answer is known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from benchmark.reporting import stats


def test_bootstrap_of_constant_data_is_the_constant() -> None:
    low, high = stats.bootstrap_ci([0.4, 0.4, 0.4])
    assert low == high == pytest.approx(0.4, rel=1e-12)
    assert stats.bootstrap_ci([7.0]) == (7.0, 7.0)


def test_bootstrap_drops_nan_and_returns_nan_for_nothing() -> None:
    assert stats.bootstrap_ci([math.nan, 2.0]) == (2.0, 2.0)
    low, high = stats.bootstrap_ci([math.nan, math.nan])
    assert math.isnan(low) and math.isnan(high)


def test_bootstrap_of_two_points_spans_both() -> None:
    # The resampled mean of {0, 1} is 0 or 1 with probability 1/4 each: both are in the tails.
    assert stats.bootstrap_ci([0.0, 1.0]) == (0.0, 1.0)


def test_bootstrap_of_binary_data_matches_the_binomial_quantiles() -> None:
    # Resampled mean of five 0s and five 1s ~ Binomial(10, 1/2) / 10: 2.5 % at 2, 97.5 % at 8.
    low, high = stats.bootstrap_ci([0.0] * 5 + [1.0] * 5)
    assert (low, high) == (pytest.approx(0.2), pytest.approx(0.8))


def test_bootstrap_is_deterministic_in_its_seed_and_brackets_the_mean() -> None:
    values = [0.1, 0.5, 0.2, 0.9, 0.4]
    first = stats.bootstrap_ci(values, seed=3)
    assert first == stats.bootstrap_ci(values, seed=3)
    assert first[0] < np.mean(values) < first[1]
    low, high = stats.bootstrap_ci(values, statistic=np.median)
    assert low <= np.median(values) <= high


def test_band_collapses_where_seeds_agree() -> None:
    matrix = np.array([[0.0, 1.0, 0.5], [0.0, 0.0, 0.5], [0.0, 1.0, 0.5]])
    low, high = stats.bootstrap_band(matrix)
    assert low[0] == high[0] == 0.0 and low[2] == high[2] == 0.5
    assert low[1] == 0.0 and high[1] == 1.0
    single_low, single_high = stats.bootstrap_band(matrix[:1])
    np.testing.assert_array_equal(single_low, matrix[0])
    np.testing.assert_array_equal(single_high, matrix[0])


def test_iqm_is_the_mean_of_the_middle_half() -> None:
    assert stats.iqm([1.0, 2.0, 3.0, 100.0]) == pytest.approx(2.5)
    assert stats.iqm([0, 0, 1, 2, 3, 4, 50, 60]) == pytest.approx(2.5)
    assert stats.iqm([math.nan, 4.0]) == 4.0


def test_probability_of_improvement_on_disjoint_and_identical_sets() -> None:
    high, low = [0.6, 0.7, 0.8], [0.1, 0.2]
    assert stats.probability_of_improvement(high, low) == 1.0
    assert stats.probability_of_improvement_ci(high, low) == (1.0, 1.0)
    assert stats.probability_of_improvement(low, high) == 0.0
    assert stats.probability_of_improvement_ci(low, high) == (0.0, 0.0)
    assert stats.probability_of_improvement([0.3, 0.3], [0.3, 0.3, 0.3]) == 0.5
    assert stats.probability_of_improvement_ci([0.3, 0.3], [0.3]) == (0.5, 0.5)
    same = [0.1, 0.4, 0.7]
    assert stats.probability_of_improvement(same, same) == 0.5
    ci_low, ci_high = stats.probability_of_improvement_ci(same, same)
    assert ci_low < 0.5 < ci_high


def test_probability_of_improvement_splits_ties() -> None:
    # Pairs: (2 > 1) twice, (2 = 2) twice -> (2 + 0.5 * 2) / 4.
    assert stats.probability_of_improvement([2.0, 2.0], [1.0, 2.0]) == 0.75
    assert stats.probability_of_improvement([1.0, 3.0], [2.0]) == 0.5
    low, high = stats.probability_of_improvement_ci([1.0, 3.0], [2.0])
    assert (low, high) == (0.0, 1.0)


def test_smooth_is_a_trailing_mean_of_what_exists() -> None:
    np.testing.assert_allclose(stats.smooth([1, 2, 3, 4], 2), [1.0, 1.5, 2.5, 3.5])
    np.testing.assert_allclose(stats.smooth([1, 2, 3], 1), [1, 2, 3])
    np.testing.assert_allclose(stats.smooth([2, 4, 6], 10), [2, 3, 4])
    with pytest.raises(ValueError):
        stats.smooth([1.0], 0)


def test_smoothing_windows_span_a_fraction_of_the_series() -> None:
    assert stats.fig10_smoothing_window(1000) == 50
    assert stats.fig10_smoothing_window(10) == 1
    assert stats.fig11_smoothing_window(300) == 30
    assert stats.fig11_smoothing_window(9) == 1


def test_convergence_of_a_step_is_the_step() -> None:
    episodes = np.arange(1, 101)
    assert stats.convergence_episode(episodes, [0.0] * 50 + [1.0] * 50) == 51


def test_convergence_of_a_ramp_is_where_it_enters_the_band() -> None:
    # Level = mean of the last 21 of 0..100 = 90, range 100, band 10: from value 80 on.
    values = np.arange(101.0)
    assert stats.convergence_episode(np.arange(101), values) == 80
    # A wider band lets it in earlier: |v - 90| <= 30 from 60 on.
    assert stats.convergence_episode(np.arange(101), values, band=0.3) == 60


def test_convergence_of_flat_short_and_unsettled_series() -> None:
    assert stats.convergence_episode([5, 6, 7], [0.3, 0.3, 0.3]) == 5
    assert stats.convergence_episode([9], [0.1]) == 9
    assert math.isnan(stats.convergence_episode([], []))
    # The tail swings 0/1: no value stays within 0.1 of its mean 0.5.
    swinging = [0.0, 1.0] * 10
    assert math.isnan(stats.convergence_episode(np.arange(20), swinging))
    # A late dip past the band moves convergence after it.
    dip = [0.0] * 10 + [1.0] * 10 + [0.5] + [1.0] * 29
    assert stats.convergence_episode(np.arange(50), dip) == 21


def test_final_win_rate_averages_the_last_fifth_of_checkpoints() -> None:
    assert stats.final_win_rate([0, 0, 0, 0, 0, 0, 0, 0, 0.4, 0.6]) == pytest.approx(0.5)
    assert stats.final_win_rate([0.1, 0.2, 0.9]) == pytest.approx(0.9)
    frame = pd.DataFrame({"timesteps": [3000, 1000, 2000, 4000, 5000],
                          "win_rate": [0.2, 0.0, 0.1, 0.3, 0.7]})
    assert stats.final_win_rate(frame) == pytest.approx(0.7)
    assert math.isnan(stats.final_win_rate([]))


def test_smoothed_noisy_rise_converges_near_where_the_mean_settles() -> None:
    # 0.5 (1 - exp(-e / 100)) is within 10 % of its rise from e = 230 on; noise sd 0.1.
    rng = np.random.default_rng(1)
    episodes = np.arange(1, 1001)
    found = []
    for _ in range(5):
        values = 0.2 + 0.5 * (1 - np.exp(-episodes / 100)) + rng.normal(0, 0.1, episodes.size)
        smoothed = stats.smooth(values, stats.fig10_smoothing_window(episodes.size))
        found.append(stats.convergence_episode(episodes, smoothed))
    assert all(150 <= e <= 450 for e in found), found
