"""Where a ``bench reproduce`` profile's wall time goes (``bench perf reproduce``).

    bench perf reproduce --runs runs --markdown reports/perf.md

Each run records its own split (``train_done.json``: gradient updates, environment steps,
checkpoint writes, the rest of SB3's loop; ``eval_done.json``: evaluation), measured with
wall clocks around those parts while it ran. This module adds them up per profile and
projects the ``paper`` profile's cost on the same CPU from the per-decision and
per-checkpoint costs measured here.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from benchmark.experiments.configs import Experiment, Profile, load_experiment, load_profile
from benchmark.experiments.runs import read_json
from benchmark.reporting.report_file import markdown_table, update_section
from benchmark.reporting.results import TIMING_KEYS, load_results

PARTS: tuple[tuple[str, str], ...] = (
    ("env_s", "environment steps (game physics, sensors, expert opponent)"),
    ("gradient_s", "gradient updates (sampling, targets incl. minimax LP, backprop)"),
    ("other_s", "acting, replay-buffer writes and SB3's loop"),
    ("checkpoint_s", "checkpoint and log writes"),
    ("eval_s", "evaluation of checkpoints (100 rounds per opponent, batched)"),
)


def run_costs(runs_root: Path | str, groups: Sequence[str] | None = None) -> pd.DataFrame:
    """One row per finished run (of the run groups ``groups`` only, when given: ``fig11``,
    ``ablations.combined``): its config keys and the measured seconds of each part."""

    runs = load_results(runs_root).runs
    runs = runs[runs["trained"]]
    if groups is not None:
        runs = runs[runs["experiment"].isin(list(groups))]
    costs = runs[["experiment", "algo", "scenario", "seed", "profile", *TIMING_KEYS]].copy()
    costs["timesteps"] = runs["train_timesteps"].astype(int)
    # evaluated checkpoints: a best_and_last run evaluates every one and keeps two
    costs["checkpoints"] = runs["n_evaluations"]
    costs["opponents"] = runs["n_opponents"]
    costs["train_s"] = runs["train_wall_s"]
    costs["eval_s"] = runs["eval_wall_s"].fillna(0.0)
    return costs.reset_index(drop=True)


def project_paper(costs: pd.DataFrame, paper_timesteps: int, paper_runs_per_algo: dict[str, int],
                  checkpoint_every: int, jobs: int) -> pd.DataFrame:
    """Projected core-seconds per algorithm at the paper's budget from this profile's costs.

    Per algorithm: training seconds per decision x decisions, plus evaluation seconds per
    checkpoint and opponent x checkpoints x opponents, times the paper's number of runs.
    """
    rows = []
    for algo, group in costs.groupby("algo", sort=False):
        per_decision = group["train_s"].sum() / group["timesteps"].sum()
        opponent_checkpoints = (group["checkpoints"] * group["opponents"]).sum()
        per_checkpoint_opponent = group["eval_s"].sum() / max(opponent_checkpoints, 1)
        mean_opponents = float((group["opponents"] * group["checkpoints"]).sum()
                               / max(group["checkpoints"].sum(), 1))
        n_runs = paper_runs_per_algo.get(str(algo), 0)
        checkpoints = paper_timesteps // checkpoint_every
        train = per_decision * paper_timesteps * n_runs
        evaluation = per_checkpoint_opponent * checkpoints * mean_opponents * n_runs
        rows.append({"algo": algo, "runs": n_runs, "train_ms_per_decision": 1e3 * per_decision,
                     "eval_s_per_checkpoint_opponent": per_checkpoint_opponent,
                     "train_core_h": train / 3600, "eval_core_h": evaluation / 3600,
                     "core_h": (train + evaluation) / 3600})
    table = pd.DataFrame(rows)
    if not table.empty:
        table.attrs["wall_h"] = table["core_h"].sum() / jobs
    return table


def paper_runs_per_algorithm(paper: Profile) -> tuple[dict[str, int], int, int]:
    """The ``paper`` profile's runs of Figs. 10 and 11 per algorithm, its decisions per run
    and the checkpoint interval."""
    runs_per_algo: dict[str, int] = {}
    checkpoint_every, paper_steps = 1000, 0
    for name in ("fig10", "fig11"):
        experiment = load_experiment(name)
        assert isinstance(experiment, Experiment)
        checkpoint_every = experiment.checkpoint_every
        paper_steps = paper.timesteps or experiment.timesteps
        for algo in experiment.algorithms:
            runs_per_algo[algo] = (runs_per_algo.get(algo, 0)
                                   + len(experiment.scenarios) * len(paper.seeds))
    return runs_per_algo, paper_steps, checkpoint_every


def frame_markdown(frame: pd.DataFrame, floats: str = "{:.3g}") -> str:
    """A DataFrame as a Markdown table, floats formatted with ``floats``."""
    rows = ([floats.format(v) if isinstance(v, float) else v for v in row]
            for row in frame.itertuples(index=False))
    return "\n".join(markdown_table(frame.columns, rows))


def section_key(profile: str, groups: Sequence[str] | None = None) -> str:
    """The perf.md section of a profile's runs, or of some run groups of it."""
    key = f"bench reproduce --profile {profile}"
    return f"{key} --groups {' '.join(groups)}" if groups else key


def perf_text(runs_root: Path | str, groups: Sequence[str] | None = None) -> str | None:
    """The Markdown section for the profile stored under ``runs_root`` (None: no runs), or
    for its run groups ``groups`` only."""

    costs = run_costs(runs_root, groups)
    if costs.empty:
        return None
    manifest_path = Path(runs_root) / "manifest.json"
    manifest: dict[str, Any] = read_json(manifest_path) if manifest_path.is_file() else {}
    profile = str(costs["profile"].iloc[0])
    jobs = int(manifest.get("jobs", 1))
    total = float(costs[["train_s", "eval_s"]].sum().sum())
    share_rows = [{"part": label, "seconds": float(costs[key].sum()),
                   "share": f"{100 * costs[key].sum() / total:.1f}%"} for key, label in PARTS]
    if groups:  # the manifest is the last bench reproduce's, not these runs'
        origin = [f"- runs: the {len(costs)} finished runs of {', '.join(groups)} under "
                  f"`{runs_root}` ({total / 60:.1f} core-minutes inside the runs)"]
    else:
        origin = [
            f"- command: `{manifest.get('command', 'bench reproduce')}`",
            f"- wall time: {manifest.get('wall_s', float('nan')) / 60:.1f} min with {jobs} "
            f"job(s) for {len(costs)} runs ({total / 60:.1f} core-minutes inside the runs; "
            "the rest is process start-up, imports and the report)"]
    lines = [
        f"## `{section_key(profile, groups)}`",
        "",
        *origin,
        f"- machine: {manifest.get('machine', {}).get('cpu', '?')}, "
        f"{manifest.get('machine', {}).get('logical_cpus', '?')} logical CPUs, "
        f"torch {manifest.get('machine', {}).get('torch', '?')}, one torch thread per run",
        "",
        "Where the time inside the runs goes (wall clocks around each part, summed over runs):",
        "",
        frame_markdown(pd.DataFrame(share_rows), "{:.1f}"),
        "",
    ]
    per_algo = costs.groupby("algo", sort=False).agg(
        runs=("seed", "size"), decisions=("timesteps", "sum"), train_s=("train_s", "sum"),
        gradient_s=("gradient_s", "sum"), eval_s=("eval_s", "sum"),
        checkpoints=("checkpoints", "sum")).reset_index()
    per_algo["train_ms_per_decision"] = 1e3 * per_algo["train_s"] / per_algo["decisions"]
    per_algo["gradient_share"] = (100 * per_algo["gradient_s"] / per_algo["train_s"]).map(
        "{:.0f}%".format)
    per_algo["eval_s_per_checkpoint"] = per_algo["eval_s"] / per_algo["checkpoints"]
    lines += ["Per algorithm:", "",
              frame_markdown(per_algo[["algo", "runs", "decisions", "train_ms_per_decision",
                                  "gradient_share", "eval_s_per_checkpoint"]]), ""]
    if profile != "paper":
        paper = load_profile("paper")
        runs_per_algo, paper_steps, checkpoint_every = paper_runs_per_algorithm(paper)
        projection = project_paper(costs, paper_steps, runs_per_algo, checkpoint_every, jobs)
        lines += [
            f"Projected `paper` profile on this CPU ({paper_steps:,} decisions per run, "
            f"{len(paper.seeds)} seeds, figs 10 and 11), from the costs above; it assumes "
            "the cost per decision and per checkpoint stays as measured (rounds that last "
            "longer as agents improve would make evaluation dearer):",
            "",
            frame_markdown(projection[["algo", "runs", "train_ms_per_decision", "train_core_h",
                                  "eval_core_h", "core_h"]]),
            "",
            f"Total: {projection['core_h'].sum():.0f} core-hours, about "
            f"{projection.attrs.get('wall_h', float('nan')):.0f} h of wall time with {jobs} "
            f"job(s).",
        ]
    return "\n".join(lines)


def write_perf_section(runs_root: Path | str, perf_md: Path | str,
                       groups: Sequence[str] | None = None) -> Path | None:
    """Rewrite this profile's (or these run groups') section of ``perf_md`` (other
    sections stay as they are)."""
    text = perf_text(runs_root, groups)
    if text is None:
        return None
    key = text.split("\n", 1)[0].removeprefix("## `").removesuffix("`")
    return update_section(perf_md, key, text, "Performance")


