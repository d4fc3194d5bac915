"""The statistics behind the figures and tables: small pure functions on numpy arrays.

Everything that is aggregated "over seeds" goes through these functions, so that the
figures, the tables and REPORT.md agree on one definition of each number:

- confidence intervals are percentile bootstraps over seeds (``bootstrap_ci``);
- the interquartile mean is the 25 %-trimmed mean (``iqm``), over opponents x seeds pooled
  with a stratified bootstrap interval (``stratified_bootstrap_iqm_ci``, as rliable);
- the probability of improvement is the one of Agarwal et al. (2021, rliable);
- the convergence episode has one definition (``convergence_episode``), used for Fig. 10
  (normalised return per episode) and Fig. 11 (wins against the expert per checkpoint);
- the final win rate of a seed is the mean over its last checkpoints (``final_win_rate``).

NaN rule: NaN values (a seed that never converged, a missing checkpoint) are dropped
before any statistic; a statistic of nothing is NaN.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats as scipy_stats

CONFIDENCE: float = 0.95
N_RESAMPLES: int = 10_000
# Resamples per point of a confidence band (one bootstrap per episode index): enough
# for a drawn band, and keeps a 1000-episode band in memory.
BAND_RESAMPLES: int = 2_000

CONVERGENCE_BAND: float = 0.1
"""A series has converged once it stays within this fraction of its range of its level."""
CONVERGENCE_TAIL: float = 0.2
"""The level of a series is the mean of this last fraction of it."""

FIG10_SMOOTHING_FRACTION: float = 0.05
"""The trailing moving average of a Fig. 10 curve (per seed, before the mean over seeds
and before the convergence episode) spans this fraction of the episodes: 50 of the
paper's ~1000. A fixed 10 episodes leaves an episode-to-episode spread of 0.1 at about
0.03, so a band of 0.1 x range is crossed again by chance late in any long run and every
convergence episode lands near the end; 5 % of the run keeps the chance crossings out
at every profile's length."""

FIG11_SMOOTHING_FRACTION: float = 0.1
"""The same for a seed's wins per checkpoint before its Fig. 11 convergence episode:
100 rounds per checkpoint give a binomial spread of about 5 wins, as large as the band of
a 50-win rise, so the average spans 10 % of the checkpoints (30 of 300 at paper scale;
none below 10 checkpoints)."""


def smoothing_window(n_points: int, fraction: float) -> int:
    """Points in a trailing moving average spanning ``fraction`` of ``n_points`` (>= 1)."""
    return max(1, int(n_points * fraction))


def fig10_smoothing_window(n_episodes: int) -> int:
    """Episodes averaged in a Fig. 10 curve of ``n_episodes``."""
    return smoothing_window(n_episodes, FIG10_SMOOTHING_FRACTION)


def fig11_smoothing_window(n_checkpoints: int) -> int:
    """Checkpoints averaged before a Fig. 11 convergence episode."""
    return smoothing_window(n_checkpoints, FIG11_SMOOTHING_FRACTION)

FINAL_WINDOW: float = 0.2
"""The final win rate of a seed is the mean over this last fraction of its checkpoints."""


def _finite(values: ArrayLike) -> np.ndarray:
    array = np.asarray(values, dtype=float).ravel()
    return array[~np.isnan(array)]


def _vectorised(statistic: Callable[..., Any]) -> Callable[..., np.ndarray]:
    """``statistic`` as a function of ``(sample, axis)``, as scipy's bootstrap wants."""

    def along_axis(sample: np.ndarray, axis: int = -1) -> np.ndarray:
        try:
            return np.asarray(statistic(sample, axis=axis))
        except TypeError:
            return np.apply_along_axis(statistic, axis, sample)

    return along_axis


def bootstrap_ci(values: ArrayLike, statistic: Callable[..., Any] = np.mean,
                 confidence: float = CONFIDENCE, n_resamples: int = N_RESAMPLES,
                 seed: int = 0) -> tuple[float, float]:
    """Percentile-bootstrap confidence interval of ``statistic`` over ``values`` (seeds).

    NaNs are dropped first. No value left gives ``(nan, nan)``; one value ``v`` (or all
    values equal) gives ``(v, v)``: resampling cannot move it. Deterministic in ``seed``.
    """
    sample = _finite(values)
    if sample.size == 0:
        return math.nan, math.nan
    if sample.size == 1 or np.all(sample == sample[0]):
        point = float(statistic(sample))
        return point, point
    result = scipy_stats.bootstrap(
        (sample,), _vectorised(statistic), vectorized=True, n_resamples=n_resamples,
        confidence_level=confidence, method="percentile", random_state=np.random.default_rng(seed),
    )
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


def bootstrap_band(matrix: ArrayLike, confidence: float = CONFIDENCE,
                   n_resamples: int = BAND_RESAMPLES, seed: int = 0) -> tuple[np.ndarray,
                                                                              np.ndarray]:
    """Pointwise bootstrap interval of the mean of ``matrix`` (seeds x points) over seeds.

    The seeds are resampled once for all points (one set of resampled seed indices), so
    the band is the same object as ``bootstrap_ci`` of each column. One seed, or a column
    equal across seeds, collapses the band onto the mean.
    """
    data = np.asarray(matrix, dtype=float)
    if data.ndim != 2:
        raise ValueError(f"expected seeds x points, got shape {data.shape}")
    mean = data.mean(axis=0)
    if data.shape[0] < 2:
        return mean.copy(), mean.copy()
    rng = np.random.default_rng(seed)
    low = np.empty_like(mean)
    high = np.empty_like(mean)
    tail = 100.0 * (1.0 - confidence) / 2.0
    # Chunk the points so that (resamples x seeds x points) stays small.
    chunk = max(1, 4_000_000 // (n_resamples * data.shape[0]))
    indices = rng.integers(0, data.shape[0], size=(n_resamples, data.shape[0]))
    for start in range(0, data.shape[1], chunk):
        block = data[:, start:start + chunk]
        means = block[indices].mean(axis=1)
        low[start:start + chunk], high[start:start + chunk] = np.percentile(
            means, [tail, 100.0 - tail], axis=0)
    constant = np.all(data == data[0], axis=0)
    low[constant] = mean[constant]
    high[constant] = mean[constant]
    return low, high


def iqm(values: ArrayLike) -> float:
    """Interquartile mean: the mean of the middle half, robust to one odd seed."""
    sample = _finite(values)
    if sample.size == 0:
        return math.nan
    return float(scipy_stats.trim_mean(sample, 0.25))


def stratified_bootstrap_iqm_ci(groups: Sequence[ArrayLike], confidence: float = CONFIDENCE,
                                n_resamples: int = N_RESAMPLES,
                                seed: int = 0) -> tuple[float, float]:
    """Percentile interval of the IQM of the pooled ``groups`` (one per task, each its
    runs), resampling runs with replacement within each group (rliable's stratified
    bootstrap). Deterministic in ``seed``; a single pooled value gives ``(v, v)``."""
    samples = [_finite(group) for group in groups]
    samples = [sample for sample in samples if sample.size]
    if not samples:
        return math.nan, math.nan
    pooled = np.concatenate(samples)
    if pooled.size == 1 or np.all(pooled == pooled[0]):
        return float(iqm(pooled)), float(iqm(pooled))
    rng = np.random.default_rng(seed)
    resampled = np.concatenate(
        [sample[rng.integers(0, sample.size, (n_resamples, sample.size))] for sample in samples],
        axis=1)
    values = scipy_stats.trim_mean(resampled, 0.25, axis=1)
    alpha = (1.0 - confidence) / 2.0
    return float(np.quantile(values, alpha)), float(np.quantile(values, 1.0 - alpha))


def _improvement(x: np.ndarray, y: np.ndarray, axis: int = -1) -> np.ndarray:
    x = np.moveaxis(np.asarray(x, dtype=float), axis, -1)
    y = np.moveaxis(np.asarray(y, dtype=float), axis, -1)
    greater = (x[..., :, None] > y[..., None, :]).mean(axis=(-2, -1))
    equal = (x[..., :, None] == y[..., None, :]).mean(axis=(-2, -1))
    return greater + 0.5 * equal


def probability_of_improvement(x: ArrayLike, y: ArrayLike) -> float:
    """P(X > Y) + 0.5 P(X = Y) over every pair of a seed of X and a seed of Y.

    Agarwal et al. (2021): the chance that a run of X beats a run of Y, ties split.
    """
    a, b = _finite(x), _finite(y)
    if a.size == 0 or b.size == 0:
        return math.nan
    return float(_improvement(a, b))


def probability_of_improvement_ci(x: ArrayLike, y: ArrayLike, confidence: float = CONFIDENCE,
                                  n_resamples: int = N_RESAMPLES,
                                  seed: int = 0) -> tuple[float, float]:
    """Bootstrap interval of ``probability_of_improvement``, seeds of X and Y resampled
    independently. A side with one seed is held fixed (it cannot be resampled)."""
    a, b = _finite(x), _finite(y)
    if a.size == 0 or b.size == 0:
        return math.nan, math.nan
    point = float(_improvement(a, b))
    if a.size == 1 and b.size == 1:
        return point, point
    rng = np.random.default_rng(seed)
    kwargs: dict[str, Any] = dict(vectorized=True, n_resamples=n_resamples, method="percentile",
                                  confidence_level=confidence, random_state=rng)
    if a.size > 1 and b.size > 1:
        samples: Sequence[np.ndarray] = (a, b)
        statistic: Callable[..., np.ndarray] = _improvement
        kwargs["paired"] = False
    elif a.size > 1:
        samples = (a,)

        def statistic(s: np.ndarray, axis: int = -1) -> np.ndarray:
            return _improvement(s, np.broadcast_to(b, s.shape[:-1] + b.shape), axis)
    else:
        samples = (b,)

        def statistic(s: np.ndarray, axis: int = -1) -> np.ndarray:
            return _improvement(np.broadcast_to(a, s.shape[:-1] + a.shape), s, axis)

    # Every resample scoring the same (disjoint sets) is a degenerate but exact interval.
    if np.all(a[:, None] > b[None, :]) or np.all(a[:, None] < b[None, :]):
        return point, point
    result = scipy_stats.bootstrap(samples, statistic, **kwargs)
    low, high = result.confidence_interval.low, result.confidence_interval.high
    return float(low), float(high)


def smooth(values: ArrayLike, window: int) -> np.ndarray:
    """Trailing moving average over ``window`` points; the first points average what exists.

    Trailing (not centred) so that a smoothed value only uses what had happened by then.
    """
    if window < 1:
        raise ValueError(f"window must be >= 1, got {window}")
    data = np.asarray(values, dtype=float).ravel()
    if data.size == 0:
        return data.copy()
    cumulative = np.concatenate(([0.0], np.cumsum(data)))
    ends = np.arange(1, data.size + 1)
    starts = np.maximum(0, ends - window)
    return (cumulative[ends] - cumulative[starts]) / (ends - starts)


def series_level(values: ArrayLike, tail: float = CONVERGENCE_TAIL) -> float:
    """The level a series settles at: the mean of its last ``tail`` fraction (>= 1 point).

    Reported beside every convergence episode, since converging says nothing of where to:
    a curve flat at zero wins has converged at its first point.
    """
    y = np.asarray(values, dtype=float).ravel()
    if y.size == 0:
        return math.nan
    n_tail = max(1, math.ceil(tail * y.size - 1e-9))
    return float(y[-n_tail:].mean())


def convergence_episode(episodes: ArrayLike, values: ArrayLike, band: float = CONVERGENCE_BAND,
                        tail: float = CONVERGENCE_TAIL) -> float:
    """The first episode from which the series stays near its final level.

    Definition (the one used for Fig. 10 and Fig. 11): let ``L`` be the mean of the last
    ``tail`` fraction (at least one point) of the series and ``R = max - min`` its range.
    The convergence episode is the first ``episodes[i]`` such that every value from ``i``
    on lies within ``band * R`` of ``L``. A series shorter than 2 points, or flat, has
    converged at its first episode. When even the last value lies outside the band (the
    tail itself swings by more than the band), the series has not converged: NaN.

    ``values`` is the series as it should be judged: smooth it first where the caller's
    figure does (Fig. 10 with ``fig10_smoothing_window``, Fig. 11 with
    ``fig11_smoothing_window``).
    """
    x = np.asarray(episodes, dtype=float).ravel()
    y = np.asarray(values, dtype=float).ravel()
    if x.size != y.size:
        raise ValueError(f"{x.size} episodes for {y.size} values")
    if y.size == 0:
        return math.nan
    if y.size < 2:
        return float(x[0])
    value_range = float(y.max() - y.min())
    if value_range == 0.0:
        return float(x[0])
    level = series_level(y, tail)
    inside = np.abs(y - level) <= band * value_range * (1.0 + 1e-12)
    if not inside[-1]:
        return math.nan
    outside = np.flatnonzero(~inside)
    first = 0 if outside.size == 0 else int(outside[-1]) + 1
    return float(x[first])


def final_window(n_checkpoints: int) -> int:
    """How many of a run's last checkpoints make its final score: ``FINAL_WINDOW`` of
    them, at least one."""
    return max(1, math.ceil(FINAL_WINDOW * n_checkpoints - 1e-9))


def final_win_rate(evaluations: Any) -> float:
    """A seed's final win rate against one opponent: the mean win fraction over the last
    ``FINAL_WINDOW`` (at least one) of its checkpoints, so that one lucky checkpoint does
    not decide it.

    ``evaluations``: win fractions in checkpoint order, or a DataFrame with columns
    ``timesteps`` and ``win_rate`` (one seed, one opponent), sorted here by timesteps.
    """
    if hasattr(evaluations, "sort_values"):
        rates = evaluations.sort_values("timesteps")["win_rate"].to_numpy(dtype=float)
    else:
        rates = np.asarray(evaluations, dtype=float).ravel()
    if rates.size == 0:
        return math.nan
    return float(np.mean(rates[-final_window(rates.size):]))
