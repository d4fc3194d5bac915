"""Figures 10 and 11 of the paper, drawn from stored results (matplotlib, Agg).

Every curve is a mean over seeds with a 95 % bootstrap band over seeds
(``benchmark.reporting.stats.bootstrap_band``). Colours are fixed per algorithm and per opponent,
the bootstrap is seeded and the PNG carries no timestamp or version, so the same results
give the same files. A figure with nothing to draw is not written (the function returns
None) so that the report can say the experiment is missing.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from benchmark.reporting import stats  # noqa: E402
from benchmark.reporting.results import ALGOS, OPPONENTS, Results, display_name  # noqa: E402
from benchmark.reporting.tables import fig10_series, fig11_scenario, fig11_series  # noqa: E402
from envs.files import write_file_atomic  # noqa: E402

DPI: int = 120
ALGO_COLOURS: dict[str, str] = dict(zip(ALGOS, ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd",
                                                "#d62728"), strict=True))
OPPONENT_COLOURS: dict[str, str] = dict(zip(OPPONENTS, ("#d62728", "#1f77b4", "#2ca02c",
                                                        "#9467bd", "#7f7f7f", "#fdae6b",
                                                        "#fd8d3c", "#e6550d", "#8c564b"),
                                                    strict=True))
SCENARIO_TITLES: dict[str, str] = {"fig9a": "Fig. 9a (disadvantageous start)",
                                   "fig9b": "Fig. 9b (advantageous start)",
                                   "fig9c": "Fig. 9c"}


def _save(fig: plt.Figure, path: Path | str) -> Path:
    """Write ``fig`` as PNG atomically, without metadata that changes between runs."""
    try:
        return write_file_atomic(path, lambda tmp: fig.savefig(
            tmp, format="png", dpi=DPI, metadata={"Software": None}))
    finally:
        plt.close(fig)


def _band(ax: plt.Axes, x: np.ndarray, matrix: np.ndarray, colour: str, label: str) -> None:
    low, high = stats.bootstrap_band(matrix)
    ax.plot(x, matrix.mean(axis=0), color=colour, label=f"{label} (n={matrix.shape[0]})",
            linewidth=1.5)
    if matrix.shape[0] > 1:
        ax.fill_between(x, low, high, color=colour, alpha=0.2, linewidth=0)


def plot_fig10(results: Results, scenario: str, path: Path | str) -> Path | None:
    """Mean normalised episodic return per training episode of every algorithm in
    ``scenario``, smoothed over ``FIG10_SMOOTHING_FRACTION`` of its episodes, with its band."""
    curves = {algo: fig10_series(results, scenario, algo) for algo in ALGOS}
    curves = {algo: c for algo, c in curves.items() if c[2]}
    if not curves:
        return None
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    for algo, (episodes, smoothed, _) in curves.items():
        _band(ax, episodes, smoothed, ALGO_COLOURS[algo], display_name(algo))
    ax.set_xlabel("episode")
    ax.set_ylabel(f"normalised episodic return\n(trailing mean over "
                  f"{stats.FIG10_SMOOTHING_FRACTION:.0%} of the episodes)")
    ax.set_title(f"Fig. 10: training from {SCENARIO_TITLES.get(scenario, scenario)}")
    # The scenario's fixed return bounds put every return in [0, 1], but the curves use a
    # small part of it: the axis follows the data so that differences stay visible.
    ax.margins(y=0.15)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def _timesteps_axis(ax: plt.Axes, episodes: np.ndarray, timesteps: np.ndarray) -> None:
    """Training steps on the top axis, where episodes grow strictly (one-to-one)."""
    if episodes.size < 2 or np.any(np.diff(episodes) <= 0):
        return
    secondary = ax.secondary_xaxis(
        "top", functions=(lambda e: np.interp(e, episodes, timesteps),
                          lambda t: np.interp(t, timesteps, episodes)))
    secondary.set_xlabel("training steps")


def plot_fig11_panel(results: Results, algo: str, path: Path | str) -> Path | None:
    """Wins out of 100 rounds per checkpoint of ``algo`` (trained from 9c) against each
    opponent: mean over seeds with its band; x = training episodes at the checkpoint
    (mean over seeds), training steps on the top axis."""
    curves = {opponent: fig11_series(results, algo, opponent) for opponent in OPPONENTS}
    curves = {o: c for o, c in curves.items() if c[3]}
    if not curves:
        return None
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    for opponent, (_, episode_matrix, wins, _) in curves.items():
        _band(ax, episode_matrix.mean(axis=0), wins, OPPONENT_COLOURS[opponent], f"vs {opponent}")
    timesteps, episode_matrix, _, _ = next(iter(curves.values()))
    _timesteps_axis(ax, episode_matrix.mean(axis=0), timesteps)
    ax.set_xlabel("training episodes (mean over seeds)")
    ax.set_ylabel("wins out of 100 rounds")
    ax.set_title(f"Fig. 11: {display_name(algo)} trained from "
                 f"{SCENARIO_TITLES.get(fig11_scenario(), fig11_scenario())}")
    ax.set_ylim(-2, 102)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def plot_fig11_overlay(results: Results, path: Path | str) -> Path | None:
    """Every algorithm's wins out of 100 against the expert on one plot."""
    curves = {algo: fig11_series(results, algo, "expert") for algo in ALGOS}
    curves = {a: c for a, c in curves.items() if c[3]}
    if not curves:
        return None
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    for algo, (_, episode_matrix, wins, _) in curves.items():
        _band(ax, episode_matrix.mean(axis=0), wins, ALGO_COLOURS[algo], display_name(algo))
    ax.set_xlabel("training episodes (mean over seeds)")
    ax.set_ylabel("wins out of 100 rounds vs expert")
    ax.set_title("Fig. 11: wins against the expert, all algorithms (9c)")
    ax.set_ylim(-2, 102)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)
