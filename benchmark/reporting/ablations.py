"""The ablation tables (``reports/ablations.md``): every variant of an experiment with
variants, side by side, and each one's change against the reading it modifies.

A run's score against one opponent is the mean over its last ``FINAL_WINDOW`` of
checkpoints (as the win-rate tables), of: wins, losses, red's kills and crashes (fractions
of rounds) and the hits each side scored per round; and the standard deviation of the win
fraction over those checkpoints (``win_sd``), how much the greedy policy changes from one
checkpoint to the next. Per variant the runs' scores are
averaged over seeds with a Student-t 95 % interval (with 3 seeds a percentile bootstrap
can only return one of ten resampled means, and covers far less than 95 %). The "all"
columns first average a run over every evaluation opponent.

A variant named ``X_without_Y`` or ``X_Y`` (its name starts with another variant's name
and an underscore) is compared with that variant; any other with the experiment's first
variant (the paper-literal reading); a variant's ``compared_with`` list overrides this
(the first of them with runs of the algorithm). The change is a difference of seed means
with a Welch 95 % interval (only with 2 seeds or more on each side); "moves" marks an
interval that excludes zero. A variant that trains longer than its reference is scored
for the change at the reference's budget (its checkpoints up to that many decisions), so
that both sides are compared at equal decisions.

For the variants an experiment names in ``growth_of``, a second table gives the win % in
each of ``GROWTH_STAGES`` equal stages of the run's decisions (a run's mean over the
checkpoints in the stage, then the mean over seeds) and at the last checkpoint alone:
whether the score at the end of the budget is still rising.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats as scipy_stats

from benchmark.experiments.configs import Experiment, load_experiment
from benchmark.reporting.results import Results, display_name
from benchmark.reporting.stats import CONFIDENCE, FINAL_WINDOW, final_window
from benchmark.reporting.tables import to_markdown
from envs.files import write_atomic

METRICS: tuple[str, ...] = ("win", "loss", "kill", "crash", "hits_scored", "hits_taken",
                            "win_sd")
HEADLINE_OPPONENTS: tuple[str, ...] = ("expert", "expert_1", "straight", "random")
GROWTH_STAGES = 5
GROWTH_OPPONENTS: tuple[str | None, ...] = ("expert", "straight", None)  # None: all


def run_scores(results: Results, experiment: str,
               max_timesteps: int | None = None) -> pd.DataFrame:
    """One row per (variant, algo, seed, opponent) of ``experiment``'s variant runs: the
    ``METRICS`` over the run's final window of checkpoints (of those up to
    ``max_timesteps`` decisions, when given)."""
    frame = results.evaluations
    prefix = f"{experiment}."
    frame = frame[frame["experiment"].str.startswith(prefix)]
    if max_timesteps is not None:
        frame = frame[frame["timesteps"] <= max_timesteps]
    rows = []
    for (label, algo, seed, opponent), group in frame.groupby(
            ["experiment", "algo", "seed", "opponent"], sort=False):
        group = group.sort_values("timesteps")
        tail = group.tail(final_window(len(group)))
        rounds = tail["rounds"].to_numpy(dtype=float)
        wins = tail["wins"].to_numpy(dtype=float) / rounds
        rows.append({
            "variant": label.removeprefix(prefix), "algo": algo, "seed": int(seed),
            "opponent": opponent,
            "win": float(np.mean(wins)),
            "loss": float(np.mean(tail["losses"] / rounds)),
            "kill": float(np.mean(tail["kills_red"] / rounds)),
            "crash": float(np.mean(tail["crashes_red"] / rounds)),
            "hits_scored": float(np.mean(tail["hits_red"] / rounds)),
            "hits_taken": float(np.mean(tail["hits_blue"] / rounds)),
            "win_sd": float(np.std(wins, ddof=1)) if wins.size > 1 else 0.0,
            "timesteps": int(tail["timesteps"].max()),
        })
    return pd.DataFrame(rows, columns=["variant", "algo", "seed", "opponent", *METRICS,
                                       "timesteps"])


def t_interval(values: Sequence[float]) -> tuple[float, float, float]:
    """``(mean, low, high)``: Student-t 95 % interval of the mean (one value: itself)."""
    sample = np.asarray([v for v in values if not math.isnan(v)], dtype=float)
    if sample.size == 0:
        return math.nan, math.nan, math.nan
    mean = float(sample.mean())
    if sample.size == 1:
        return mean, mean, mean
    half = float(scipy_stats.t.ppf(0.5 + CONFIDENCE / 2, sample.size - 1)
                 * sample.std(ddof=1) / math.sqrt(sample.size))
    return mean, mean - half, mean + half


def welch_interval(first: Sequence[float], second: Sequence[float]) -> tuple[float, float, float]:
    """``(difference, low, high)`` of mean(first) - mean(second), Welch 95 % interval."""
    a, b = np.asarray(first, dtype=float), np.asarray(second, dtype=float)
    if a.size == 0 or b.size == 0:
        return math.nan, math.nan, math.nan
    difference = float(a.mean() - b.mean())
    va = a.var(ddof=1) / a.size if a.size > 1 else 0.0
    vb = b.var(ddof=1) / b.size if b.size > 1 else 0.0
    se = math.sqrt(va + vb)
    if se == 0.0:
        return difference, difference, difference
    dof_terms = (va**2 / (a.size - 1) if a.size > 1 else 0.0) + (
        vb**2 / (b.size - 1) if b.size > 1 else 0.0)
    dof = (va + vb) ** 2 / dof_terms if dof_terms > 0 else 1.0
    half = float(scipy_stats.t.ppf(0.5 + CONFIDENCE / 2, dof)) * se
    return difference, difference - half, difference + half


def reference_of(variant: str, names: Sequence[str]) -> str | None:
    """The variant ``variant`` modifies: the longest other name it extends with ``_``,
    else the first variant; None for the first variant itself."""
    if variant == names[0]:
        return None
    parents = [n for n in names if n != variant and variant.startswith(f"{n}_")]
    return max(parents, key=len) if parents else names[0]


def per_seed(scores: pd.DataFrame, opponent: str | None, metric: str) -> pd.Series:
    """One value per seed: against ``opponent``, or averaged over every opponent (None)."""
    chosen = scores if opponent is None else scores[scores["opponent"] == opponent]
    return chosen.groupby("seed")[metric].mean()


def percent_interval(mean: float, low: float, high: float) -> str:
    if math.isnan(mean):
        return "–"
    if low == high:
        return f"{100 * mean:.0f}"
    return f"{100 * mean:.0f} [{100 * max(low, 0.0):.0f}, {100 * min(high, 1.0):.0f}]"


def rate_interval(mean: float, low: float, high: float, high_bound: float = math.inf,
                  low_bound: float = 0.0) -> str:
    """``mean [low, high]`` to two decimals, the interval clipped to ``[low_bound, high_bound]``."""
    if math.isnan(mean):
        return "–"
    if low == high:
        return f"{mean:.2f}"
    return f"{mean:.2f} [{max(low, low_bound):.2f}, {min(high, high_bound):.2f}]"


def chosen_reference(variant: str, names: Sequence[str], present: Sequence[str],
                     compared_with: Sequence[str] | None = None) -> str | None:
    """What ``variant`` is compared with: the first of ``compared_with`` that has runs
    (``present``), else its first entry; by default :func:`reference_of`."""
    if not compared_with:
        return reference_of(variant, names)
    return next((name for name in compared_with if name in present), compared_with[0])


def ablation_table(scores: pd.DataFrame, algo: str, names: Sequence[str],
                   compared_with: dict[str, list[str]] | None = None,
                   scores_until: Callable[[int], pd.DataFrame] | None = None) -> pd.DataFrame:
    """One row per variant of ``algo`` (in the experiment's order).

    ``compared_with`` maps a variant to its own references; ``scores_until(decisions)``
    scores every run on its checkpoints up to that budget (for a variant that trained
    longer than its reference)."""
    rows = []
    mine = scores[scores["algo"] == algo]
    present = [n for n in names if n in set(mine["variant"])]
    for variant in present:
        runs = mine[mine["variant"] == variant]
        row: dict[str, object] = {"variant": variant, "seeds": runs["seed"].nunique(),
                                  "decisions": int(runs["timesteps"].max())}
        for opponent in HEADLINE_OPPONENTS:
            row[f"win % vs {opponent}"] = percent_interval(*t_interval(
                per_seed(runs, opponent, "win").to_list()))
        for metric, label in (("win", "win % all"), ("kill", "kill % all"),
                              ("loss", "loss % all"), ("crash", "crash % all")):
            row[label] = percent_interval(*t_interval(per_seed(runs, None, metric).to_list()))
        for metric, label in (("hits_scored", "hits scored/round"),
                              ("hits_taken", "hits taken/round")):
            row[label] = rate_interval(*t_interval(per_seed(runs, None, metric).to_list()))
        row["win % sd over checkpoints"] = percent_interval(*t_interval(
            per_seed(runs, None, "win_sd").to_list()))
        reference = chosen_reference(variant, names, present,
                                     (compared_with or {}).get(variant))
        seeds = min(runs["seed"].nunique(),
                    mine[mine["variant"] == (reference or variant)]["seed"].nunique())
        if reference is None:
            row["vs"] = ""
            row["Δ win % all"] = ""
        elif reference not in present:
            row["vs"] = reference
            row["Δ win % all"] = "– (not run)"
        elif seeds < 2:  # no interval from one seed: its spread is unknown
            row["vs"] = reference
            row["Δ win % all"] = "– (needs 2+ seeds each)"
        else:
            theirs = mine[mine["variant"] == reference]
            budget = int(theirs["timesteps"].max())
            ours, row["vs"] = runs, reference
            if row["decisions"] > budget and scores_until is not None:
                ours = scores_until(budget)
                ours = ours[(ours["algo"] == algo) & (ours["variant"] == variant)]
                row["vs"] = f"{reference} (both at {budget:,})"
            elif row["decisions"] < budget and scores_until is not None:
                theirs = scores_until(int(row["decisions"]))
                theirs = theirs[(theirs["algo"] == algo) & (theirs["variant"] == reference)]
                row["vs"] = f"{reference} (both at {int(row['decisions']):,})"
            difference, low, high = welch_interval(
                per_seed(ours, None, "win").to_list(), per_seed(theirs, None, "win").to_list())
            moves = " moves" if not math.isnan(low) and (low > 0 or high < 0) else ""
            row["Δ win % all"] = (f"{100 * difference:+.0f} [{100 * low:+.0f}, "
                                  f"{100 * high:+.0f}]{moves}")
        rows.append(row)
    return pd.DataFrame(rows)


def growth_table(results: Results, experiment: str, variant: str,
                 stages: int = GROWTH_STAGES) -> pd.DataFrame:
    """One row per algorithm and opponent (``GROWTH_OPPONENTS``; "all" averages every
    evaluation opponent) of ``variant``'s runs: win % per stage of training and at the
    last checkpoint, each the mean over seeds with a Student-t 95 % interval."""
    frame = results.evaluations
    frame = frame[frame["experiment"] == f"{experiment}.{variant}"]
    rows = []
    for algo, runs in frame.groupby("algo", sort=False):
        budget = int(runs["timesteps"].max())
        width = budget / stages
        runs = runs.assign(win=runs["wins"] / runs["rounds"],
                           stage=np.minimum(np.ceil(runs["timesteps"] / width - 1e-9) - 1,
                                            stages - 1).clip(lower=0).astype(int))
        last = runs.groupby("seed")["timesteps"].transform("max") == runs["timesteps"]
        labels = [f"{int(k * width):,}–{int((k + 1) * width):,}" for k in range(stages)]
        for opponent in GROWTH_OPPONENTS:
            mine = runs if opponent is None else runs[runs["opponent"] == opponent]
            row: dict[str, object] = {"algorithm": display_name(str(algo)),
                                      "vs": opponent or "all",
                                      "seeds": mine["seed"].nunique()}
            per_stage = mine.groupby(["stage", "seed"])["win"].mean().reset_index()
            for k, label in enumerate(labels):
                seeds = per_stage[per_stage["stage"] == k]["win"]
                row[label] = percent_interval(*t_interval(seeds.to_list()))
            at_last = mine[last.loc[mine.index]].groupby("seed")["win"].mean()
            row[f"at {budget:,}"] = percent_interval(*t_interval(at_last.to_list()))
            rows.append(row)
    return pd.DataFrame(rows)


def build_ablation_report(results: Results, out: Path | str, experiment: str = "ablations",
                          scores: pd.DataFrame | None = None) -> Path | None:
    """Write ``<out>/ablations.md`` (and its CSV of per-run scores) when the runs of
    ``experiment``'s variants exist; None when there are none. ``scores``: their
    :func:`run_scores`, when the caller has them already."""
    if scores is None:
        scores = run_scores(results, experiment)
    if scores.empty:
        return None
    config = load_experiment(experiment)
    assert isinstance(config, Experiment)
    names = list(config.variants)
    out = Path(out)
    tables = out / "tables"
    tables.mkdir(parents=True, exist_ok=True)
    write_atomic(tables / "ablations_per_run.csv", scores.to_csv(index=False))
    opponents = ", ".join(config.evaluation.opponents)
    lines = [
        "# Ablations: which reading of the game the algorithms can learn", "",
        f"Generated by `bench report` from the runs of `paper_configs/experiments/"
        f"{experiment}.yaml` (train them with `make ablations`). {config.description}.", "",
        f"Each run trains from {', '.join(config.scenarios)} against "
        f"`{config.training_opponent}` (or the variant's curriculum) and is evaluated from "
        f"the scenario's fixed posture against {opponents}, {config.evaluation.rounds} "
        f"rounds per checkpoint. A run's score is the mean over its last "
        f"{FINAL_WINDOW:.0%} of checkpoints; cells are the mean over seeds with a "
        "Student-t 95 % interval. \"all\" averages every evaluation opponent. "
        "Δ is the change of \"win % all\" against the variant in column \"vs\" (Welch 95 % "
        "interval; \"moves\": it excludes 0). Kills: rounds red won by a third hit (the "
        "rest of its wins are the opponent's crashes); crashes: red went below the hard "
        "deck. \"win % sd over checkpoints\": the standard deviation of a run's win % "
        "against one opponent over its scored checkpoints, averaged over the opponents "
        "(0: the greedy policy plays the same from one checkpoint to the next).", "",
        "[per-run scores (CSV)](tables/ablations_per_run.csv)", ""]
    compared_with = {name: v.compared_with for name, v in config.variants.items()
                     if v.compared_with}
    cache: dict[int, pd.DataFrame] = {}

    def scores_until(decisions: int) -> pd.DataFrame:
        if decisions not in cache:
            cache[decisions] = run_scores(results, experiment, decisions)
        return cache[decisions]

    for algo in sorted(set(scores["algo"]), key=lambda a: (a != "dqn", a)):
        table = ablation_table(scores, algo, names, compared_with, scores_until)
        lines += [f"## {display_name(algo)}", "", to_markdown(table), ""]
    run = set(scores["variant"])
    for variant in config.growth_of or []:
        if variant not in run:
            continue
        lines += [f"## How win % grows with training: {variant}", "",
                  f"Win % in each of {GROWTH_STAGES} equal stages of the runs' decisions "
                  f"(a run's mean over the "
                  f"checkpoints in it, then the mean over seeds) and at the last checkpoint "
                  f"alone; \"all\" averages every evaluation opponent.", "",
                  to_markdown(growth_table(results, experiment, variant)), ""]
    waiting = [name for name in names if name not in run]
    if waiting:
        lines += [f"Not run yet ({len(waiting)} of {len(names)} variants): "
                  f"{', '.join(waiting)}.", ""]
    lines += ["## Variants", ""]
    for name, variant in config.variants.items():
        changes = ", ".join(f"`{k}={v}`" for k, v in variant.set.items()) or "nothing"
        lines.append(f"- **{name}**: {variant.description or 'see its name'} ({changes})")
    lines.append("")
    return write_atomic(out / "ablations.md", "\n".join(lines))
