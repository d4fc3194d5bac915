"""The report's tables as DataFrames, and their CSV and Markdown files.

Each table is computed from ``benchmark.reporting.results.Results`` with the statistics of
``benchmark.reporting.stats``; the per-seed series behind Fig. 10 and Fig. 11 are built here too, so
that a figure and the table beside it read the same numbers.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pandas as pd

from benchmark.experiments.configs import Experiment, load_experiment
from benchmark.reporting import stats
from benchmark.reporting.report_file import markdown_table
from benchmark.reporting.results import ALGOS, OPPONENTS, Results, display_name
from envs.files import write_atomic


@functools.cache
def _experiment_scenarios(name: str) -> tuple[str, ...]:
    experiment = load_experiment(name)
    assert isinstance(experiment, Experiment), f"{name} trains no runs of its own"
    return tuple(experiment.scenarios)


def fig10_scenarios() -> tuple[str, ...]:
    """Fig. 10's postures in panel order, as ``experiments/fig10.yaml`` lists them."""
    return _experiment_scenarios("fig10")


def fig11_scenario() -> str:
    """The posture Fig. 11's runs start from (``experiments/fig11.yaml``)."""
    return _experiment_scenarios("fig11")[0]


def fig10_series(results: Results, scenario: str,
                 algo: str) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """``(episodes, smoothed, seeds)`` of one algorithm in Fig. 10.

    ``smoothed`` is seeds x episodes: each seed's normalised return, smoothed with
    ``fig10_smoothing_window`` of the episodes every seed reached (the series are cut to
    those first).
    """
    frame = results.episodes_of("fig10", scenario, algo)
    if frame.empty:
        return np.empty(0), np.empty((0, 0)), []
    seeds = sorted(int(s) for s in frame["seed"].unique())
    series = [frame[frame["seed"] == seed].sort_values("episode") for seed in seeds]
    length = min(len(s) for s in series)
    episodes = series[0]["episode"].to_numpy(dtype=float)[:length]
    window = stats.fig10_smoothing_window(length)
    smoothed = np.stack([
        stats.smooth(s["normalised_return"].to_numpy(dtype=float)[:length], window)
        for s in series])
    return episodes, smoothed, seeds


def fig11_series(results: Results, algo: str,
                 opponent: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[int]]:
    """``(timesteps, episodes, wins, seeds)`` of one algorithm against one opponent.

    The checkpoints every seed evaluated; ``episodes`` is seeds x checkpoints (training
    episodes finished at each checkpoint, which differs between seeds), ``wins`` is
    seeds x checkpoints, wins per 100 rounds.
    """
    frame = results.evaluations_of("fig11", fig11_scenario(), algo, opponent)
    if frame.empty:
        return np.empty(0), np.empty((0, 0)), np.empty((0, 0)), []
    seeds = sorted(int(s) for s in frame["seed"].unique())
    common = sorted(set.intersection(*(set(frame.loc[frame["seed"] == s, "timesteps"])
                                       for s in seeds)))
    frame = frame[frame["timesteps"].isin(common)].sort_values(["seed", "timesteps"])
    shape = (len(seeds), len(common))
    episodes = frame["episodes"].to_numpy(dtype=float).reshape(shape)
    wins = (100.0 * frame["win_rate"].to_numpy(dtype=float)).reshape(shape)
    return np.asarray(common, dtype=float), episodes, wins, seeds


def _summary(values: np.ndarray) -> dict[str, float]:
    low, high = stats.bootstrap_ci(values)
    finite = values[~np.isnan(values)]
    return {"mean": float(finite.mean()) if finite.size else math.nan, "ci_low": low,
            "ci_high": high, "n_seeds": int(values.size)}


def final_win_rates(results: Results) -> pd.DataFrame:
    """One row per experiment, scenario, algo, opponent, seed: ``final_win_rate``."""
    rows = []
    frame = results.evaluations
    for key, group in frame.groupby(["experiment", "scenario", "algo", "opponent", "seed"],
                                    sort=False):
        rows.append({**dict(zip(("experiment", "scenario", "algo", "opponent", "seed"), key,
                                strict=True)),
                     "final_win_rate": stats.final_win_rate(group)})
    return pd.DataFrame(rows, columns=["experiment", "scenario", "algo", "opponent", "seed",
                                       "final_win_rate"])


def _order(frame: pd.DataFrame) -> pd.DataFrame:
    """Rows in the paper's algorithm order, then the opponents' order."""
    keys = []
    if "algo" in frame:
        keys.append(frame["algo"].map(lambda a: ALGOS.index(a) if a in ALGOS else len(ALGOS)))
    if "opponent" in frame:
        keys.append(frame["opponent"].map(
            lambda o: OPPONENTS.index(o) if o in OPPONENTS else len(OPPONENTS)))
    if not keys or frame.empty:
        return frame.reset_index(drop=True)
    order = pd.DataFrame({f"k{i}": k for i, k in enumerate(keys)})
    leading = [c for c in ("experiment", "scenario", "figure") if c in frame]
    sort_frame = pd.concat([frame[leading], order], axis=1)
    index = sort_frame.sort_values([*leading, *order.columns], kind="stable").index
    return frame.loc[index].reset_index(drop=True)


def win_rate_table(results: Results) -> pd.DataFrame:
    """Final win rate per experiment, scenario, algo and opponent, over seeds: mean, 95 %
    bootstrap CI and the number of seeds (fractions in [0, 1]). (An interquartile mean of
    3 seeds is their mean: :func:`aggregate_table` pools opponents for it.)"""
    per_seed = final_win_rates(results)
    rows = []
    for key, group in per_seed.groupby(["experiment", "scenario", "algo", "opponent"]):
        rows.append({**dict(zip(("experiment", "scenario", "algo", "opponent"), key,
                                strict=True)),
                     **_summary(group.sort_values("seed")["final_win_rate"].to_numpy())})
    columns = ["experiment", "scenario", "algo", "opponent", "mean", "ci_low", "ci_high",
               "n_seeds"]
    return _order(pd.DataFrame(rows, columns=columns))


def aggregate_table(results: Results) -> pd.DataFrame:
    """Per experiment, scenario and algo: the final win rates of every (opponent, seed)
    pooled, as rliable aggregates tasks x runs: their interquartile mean with a stratified
    bootstrap 95 % CI (seeds resampled within each opponent), and their mean."""
    per_seed = final_win_rates(results)
    rows = []
    for key, group in per_seed.groupby(["experiment", "scenario", "algo"]):
        by_opponent = [g["final_win_rate"].to_numpy(dtype=float)
                       for _, g in group.groupby("opponent")]
        low, high = stats.stratified_bootstrap_iqm_ci(by_opponent)
        pooled = np.concatenate(by_opponent)
        rows.append({**dict(zip(("experiment", "scenario", "algo"), key, strict=True)),
                     "iqm": stats.iqm(pooled), "ci_low": low, "ci_high": high,
                     "mean": float(np.nanmean(pooled)), "n_opponents": len(by_opponent),
                     "n_scores": int(pooled.size)})
    columns = ["experiment", "scenario", "algo", "iqm", "ci_low", "ci_high", "mean",
               "n_opponents", "n_scores"]
    return _order(pd.DataFrame(rows, columns=columns))


def fig11_convergence_per_seed(results: Results, opponent: str = "expert") -> pd.DataFrame:
    """Per algo and seed: the Fig. 11 convergence episode of the wins against ``opponent``
    (smoothed over ``fig11_smoothing_window`` checkpoints, indexed by that seed's
    training episodes at each checkpoint)."""
    rows = []
    for algo in ALGOS:
        _, episodes, wins, seeds = fig11_series(results, algo, opponent)
        window = stats.fig11_smoothing_window(wins.shape[1])
        for i, seed in enumerate(seeds):
            smoothed = stats.smooth(wins[i], window)
            rows.append({"algo": algo, "seed": seed,
                         "convergence_episode": stats.convergence_episode(episodes[i], smoothed),
                         "level": stats.series_level(smoothed)})
    return pd.DataFrame(rows, columns=["algo", "seed", "convergence_episode", "level"])


def fig10_convergence_per_seed(results: Results) -> pd.DataFrame:
    """Per scenario, algo and seed: the Fig. 10 convergence episode of the smoothed
    normalised return."""
    rows = []
    for scenario in fig10_scenarios():
        for algo in ALGOS:
            episodes, smoothed, seeds = fig10_series(results, scenario, algo)
            for i, seed in enumerate(seeds):
                rows.append({"scenario": scenario, "algo": algo, "seed": seed,
                             "convergence_episode": stats.convergence_episode(episodes,
                                                                              smoothed[i]),
                             "level": stats.series_level(smoothed[i])})
    return pd.DataFrame(rows, columns=["scenario", "algo", "seed", "convergence_episode",
                                       "level"])


def convergence_table(results: Results) -> pd.DataFrame:
    """Convergence episode per figure, scenario and algo: mean over the seeds that
    converged, 95 % bootstrap CI, n_seeds and n_converged (a seed whose series never
    settles within the band is counted in n_seeds, not in the mean), and the mean level
    the series settle at (Fig. 11: wins per 100 rounds; Fig. 10: normalised return)."""
    rows = []
    fig11 = fig11_convergence_per_seed(results)
    fig10 = fig10_convergence_per_seed(results)
    parts = [("fig11", fig11_scenario(), fig11.assign(scenario=fig11_scenario()))]
    parts += [("fig10", scenario, fig10[fig10["scenario"] == scenario])
              for scenario in fig10_scenarios()]
    for figure, scenario, frame in parts:
        for algo in ALGOS:
            chosen = frame.loc[frame["algo"] == algo].sort_values("seed")
            values = chosen["convergence_episode"].to_numpy(dtype=float)
            if values.size == 0:
                continue
            summary = _summary(values)
            rows.append({"figure": figure, "scenario": scenario, "algo": algo,
                         "mean": summary["mean"], "ci_low": summary["ci_low"],
                         "ci_high": summary["ci_high"], "n_seeds": summary["n_seeds"],
                         "n_converged": int(np.sum(~np.isnan(values))),
                         "level": float(chosen["level"].mean())})
    columns = ["figure", "scenario", "algo", "mean", "ci_low", "ci_high", "n_seeds",
               "n_converged", "level"]
    frame = pd.DataFrame(rows, columns=columns)
    return frame.reset_index(drop=True)


def probability_of_improvement_table(results: Results,
                                     opponent: str = "expert") -> pd.DataFrame:
    """P(row algo > column algo) on the Fig. 11 final win rate against ``opponent``, for
    every ordered pair of algorithms with runs, with its 95 % bootstrap CI."""
    per_seed = final_win_rates(results)
    per_seed = per_seed[(per_seed["experiment"] == "fig11") & (per_seed["opponent"] == opponent)]
    values = {algo: per_seed.loc[per_seed["algo"] == algo].sort_values("seed")[
        "final_win_rate"].to_numpy() for algo in ALGOS}
    present = [algo for algo in ALGOS if values[algo].size]
    rows = []
    for row in present:
        for column in present:
            if row == column:
                continue
            low, high = stats.probability_of_improvement_ci(values[row], values[column])
            rows.append({"row": row, "column": column,
                         "probability": stats.probability_of_improvement(values[row],
                                                                         values[column]),
                         "ci_low": low, "ci_high": high})
    return pd.DataFrame(rows, columns=["row", "column", "probability", "ci_low", "ci_high"])


def _cell(value: object, digits: int) -> str:
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        return "–" if math.isnan(value) else f"{float(value):.{digits}f}"
    if value is None:
        return "–"
    text = str(value)
    return display_name(text).replace("|", "\\|")


def to_markdown(frame: pd.DataFrame, digits: int = 3) -> str:
    """A GitHub-flavoured Markdown table of ``frame``: algorithm ids shown by their
    paper names, floats with ``digits`` decimals, NaN as an en dash."""
    rows = ([_cell(v, digits) for v in record] for record in frame.itertuples(index=False))
    return "\n".join(markdown_table(frame.columns, rows)) + "\n"


def write_table(frame: pd.DataFrame, folder: Path | str, name: str,
                digits: int = 3) -> tuple[Path, Path]:
    """``<folder>/<name>.csv`` (full precision) and ``<folder>/<name>.md``, atomically."""
    folder = Path(folder)
    csv_path = write_atomic(folder / f"{name}.csv", frame.to_csv(index=False))
    md_path = write_atomic(folder / f"{name}.md", to_markdown(frame, digits))
    return csv_path, md_path
