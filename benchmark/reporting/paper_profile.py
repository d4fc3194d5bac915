"""How far the paper profile has got: REPORT.md's count of its committed runs.

The `paper` profile (Figs. 10 and 11, 300,000 decisions a run; the paper-literal reading)
is run in shards on any machines and days (``bench reproduce fig10 fig11 --profile paper
--reading paper --shard K/N``), and each finished shard's small files are committed under
``reports/paper_runs`` (``bench export``).
Those runs are kept out of the report's figures, which come from one profile's runs, and
counted here instead: which of the planned runs are finished, what each scored, and how
many bytes each leaves on disk.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from benchmark.experiments.configs import PAPER_READING, ConfigError
from benchmark.experiments.planning import PlannedRun, plan_runs
from benchmark.reporting import stats
from benchmark.reporting.ablations import percent_interval, t_interval
from benchmark.reporting.results import ALGOS, KEYS, display_name, load_results
from benchmark.reporting.tables import to_markdown

PAPER_EXPERIMENTS: tuple[str, ...] = ("fig10", "fig11")
"""The experiments whose runs the paper profile trains (Fig. 12 replays fig10's)."""
PAPER_PROFILE = "paper"
SECTION_KEY = "paper profile"
"""REPORT.md's markers around the section, which ``bench report --only paper`` rewrites."""


def run_bytes(run: PlannedRun) -> int:
    """Bytes of every file under a run's directory (what committing it costs)."""
    return sum(p.stat().st_size for p in run.paths.root.rglob("*") if p.is_file())


def finished_runs(root: Path, experiments: Sequence[str] = PAPER_EXPERIMENTS,
                  profile: str = PAPER_PROFILE) -> tuple[list[PlannedRun], list[PlannedRun]]:
    """``(planned, finished)``: every run the profile plans for ``experiments`` (directory
    order) and those finished under ``root``."""
    planned = sorted(plan_runs(list(experiments), profile, None, root, reading=PAPER_READING),
                     key=lambda r: r.paths.root.parts[-4:])
    return planned, [run for run in planned if run.paths.finished]


def final_scores(root: Path, finished: Sequence[PlannedRun]) -> pd.DataFrame:
    """Per (experiment, algo, scenario, opponent): seeds, decisions, checkpoints, the
    final win rate (``stats.final_win_rate`` per seed) as a Student-t 95 % interval over
    the finished seeds, the best checkpoint's, and a run's training and evaluation minutes."""
    results = load_results(root)
    evaluations = results.evaluations
    if evaluations.empty or not finished:
        return pd.DataFrame()
    wanted = pd.DataFrame([{"experiment": r.config.group, "algo": r.config.algo,
                            "scenario": r.config.scenario, "seed": r.config.seed}
                           for r in finished])
    mine = evaluations.merge(wanted, on=list(KEYS))
    runs = results.runs.merge(wanted, on=list(KEYS))
    minutes = (runs.groupby(["experiment", "algo", "scenario"])[["train_wall_s", "eval_wall_s"]]
               .mean() / 60.0)
    rows = []
    group_keys = ["experiment", "algo", "scenario", "opponent"]
    for (experiment, algo, scenario, opponent), frame in mine.groupby(group_keys):
        per_seed = frame.groupby("seed")
        finals = [stats.final_win_rate(seed_frame) for _, seed_frame in per_seed]
        rows.append({
            "experiment": experiment, "algo": algo, "scenario": scenario,
            "opponent": opponent, "seeds": len(finals),
            "decisions": int(frame["timesteps"].max()),
            "checkpoints": int(per_seed.size().min()),
            "final win %": percent_interval(*t_interval(finals)),
            "best checkpoint win %": f"{100 * frame['win_rate'].max():.0f}",
            "train min/run": float(minutes.loc[(experiment, algo, scenario), "train_wall_s"]),
            "eval min/run": float(minutes.loc[(experiment, algo, scenario), "eval_wall_s"]),
        })
    table = pd.DataFrame(rows)
    order = {algo: i for i, algo in enumerate(ALGOS)}
    return table.sort_values(["experiment", "scenario", "algo", "opponent"],
                             key=lambda c: c.map(order) if c.name == "algo" else c,
                             kind="stable").reset_index(drop=True)


def paper_profile_lines(root: Path, shown_as: str,
                        experiments: Sequence[str] = PAPER_EXPERIMENTS,
                        profile: str = PAPER_PROFILE) -> list[str]:
    """REPORT.md's section on the paper profile's runs committed under ``root``
    (``shown_as``: how the report names that folder)."""
    lines = [f"## The `{profile}` profile: committed runs", ""]
    try:
        planned, finished = finished_runs(root, experiments, profile)
    except ConfigError as error:
        return lines + [f"The runs of the `{profile}` profile could not be planned: {error}", ""]
    names = ", ".join(experiments)
    lines += [
        f"**{len(finished)} of the {len(planned)} runs** of {names} at `--profile {profile}` "
        f"are finished under `{shown_as}` (trained and every checkpoint evaluated). They are "
        "counted here and kept out of this report's figures, which come from one profile's "
        "runs. A "
        f"shard is run with `bench reproduce {' '.join(experiments)} --profile {profile} "
        "--reading paper --shard K/N --runs runs-paper --no-report` on any machine and "
        "committed with "
        f"`bench export {shown_as} --runs runs-paper --models`; an interrupted shard keeps its "
        "finished runs.",
        "",
    ]
    if not finished:
        return lines
    sizes = sorted(run_bytes(run) / 1e6 for run in finished)
    size = (f"{sizes[0]:.1f}" if f"{sizes[0]:.1f}" == f"{sizes[-1]:.1f}"
            else f"{sizes[0]:.1f}-{sizes[-1]:.1f}")
    lines += [
        "Finished: " + ", ".join("/".join(run.paths.root.parts[-4:]) for run in finished)
        + f". Each leaves {size} MB on disk "
        "(config, episodes, every checkpoint's evaluation, the best and the last model).", "",
        f"Final win rate: mean over the last {stats.FINAL_WINDOW:.0%} of a run's checkpoints, "
        "Student-t 95 % interval over the finished seeds; the best checkpoint is the maximum "
        "over every checkpoint of every seed (biased upward by that choice).", "",
    ]
    scores = final_scores(root, finished)
    if not scores.empty:
        scores["algo"] = scores["algo"].map(display_name)
        lines += [to_markdown(scores, digits=1), ""]
    missing = len(planned) - len(finished)
    if missing:
        lines += [f"Missing: {missing} run(s) of the `{profile}` profile.", ""]
    return lines


def paper_profile_body(root: Path, shown_as: str) -> str:
    """The section's Markdown, as REPORT.md holds it between the ``SECTION_KEY`` markers."""
    return "\n".join(paper_profile_lines(root, shown_as))


__all__ = ["PAPER_EXPERIMENTS", "PAPER_PROFILE", "SECTION_KEY", "final_scores",
           "finished_runs", "paper_profile_body", "paper_profile_lines", "run_bytes"]
