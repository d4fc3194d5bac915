"""The agents ``bench report`` keeps under ``reports/agents/``: per experiment (a variant
counts as one) and algorithm, the best evaluated checkpoint of any seed, exported as an
agent directory (:mod:`benchmark.matches.agents`) that ``load_agent`` and
``bench play --red agent:PATH`` read.

"Best" is decided on the stored evaluations alone: the highest win rate against
``expert``, then the highest mean win rate over every evaluation opponent, then the later
checkpoint. It is the strongest policy a run produced, for users to play and build on; the
tables report every seed's final checkpoints, not this selection.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from benchmark.experiments.runs import RunPaths, read_json
from benchmark.matches.agents import AGENT_FILE, MODEL_FILE, export_agent
from benchmark.reporting.results import Results
from benchmark.reporting.tables import to_markdown
from envs.files import write_atomic

SELECTION_OPPONENT = "expert"


def ranked_checkpoints(results: Results) -> pd.DataFrame:
    """Every evaluated checkpoint, best first within each (experiment, algo)."""
    frame = results.evaluations
    if frame.empty:
        return pd.DataFrame(columns=["experiment", "algo", "scenario", "seed", "timesteps",
                                     "win_vs_expert", "win_all"])
    per_checkpoint = frame.groupby(["experiment", "algo", "scenario", "seed", "timesteps"],
                                   as_index=False).agg(win_all=("win_rate", "mean"))
    expert = frame[frame["opponent"] == SELECTION_OPPONENT][
        ["experiment", "algo", "scenario", "seed", "timesteps", "win_rate"]
    ].rename(columns={"win_rate": "win_vs_expert"})
    merged = per_checkpoint.merge(expert, how="left",
                                  on=["experiment", "algo", "scenario", "seed", "timesteps"])
    merged["win_vs_expert"] = merged["win_vs_expert"].fillna(-1.0)
    merged = merged.sort_values(["experiment", "algo", "win_vs_expert", "win_all", "timesteps",
                                 "seed"], ascending=[True, True, False, False, False, True],
                                kind="stable")
    merged["win_vs_expert"] = merged["win_vs_expert"].where(merged["win_vs_expert"] >= 0)
    columns = ["experiment", "algo", "scenario", "seed", "timesteps", "win_vs_expert",
               "win_all"]
    return merged[columns].reset_index(drop=True)


def _kept(directory: Path) -> tuple[int, int] | None:
    """``(seed, timesteps)`` of the agent already kept in ``directory``, if any."""
    info = directory / AGENT_FILE
    if not (info.is_file() and (directory / MODEL_FILE).is_file()):
        return None
    data = read_json(info)
    return int(data["seed"]), int(data["timesteps"])


def keep_agents(results: Results, out: Path | str) -> pd.DataFrame:
    """Export the best checkpoint of each (experiment, algo) under ``out`` as
    ``<experiment>/<algo>/`` and write ``out/README.md`` listing them.

    A checkpoint no longer on disk (results kept without their models) is passed over,
    unless it is the agent already kept there: that one stays, so a report built from
    committed results keeps the agents an earlier report exported from full runs."""
    out = Path(out)
    paths = {(r.experiment, r.algo, r.scenario, int(r.seed)): Path(r.path)
             for r in results.runs.itertuples()}
    rows = []
    for (experiment, algo), candidates in ranked_checkpoints(results).groupby(
            ["experiment", "algo"], sort=True):
        directory = out / experiment / algo
        already = _kept(directory)
        for row in candidates.itertuples():
            run = RunPaths(paths[(experiment, algo, row.scenario, int(row.seed))])
            if run.checkpoint(int(row.timesteps)).is_file():
                target = export_agent(run, int(row.timesteps), directory)
                break
            if already == (int(row.seed), int(row.timesteps)):
                target = directory
                break
        else:
            continue
        rows.append({"agent": f"{experiment}/{algo}", "algo": algo,
                     "scenario": row.scenario, "seed": int(row.seed),
                     "decisions": int(row.timesteps), "win vs expert": row.win_vs_expert,
                     "mean win, every opponent": row.win_all,
                     "size (kB)": round((target / "model.zip").stat().st_size / 1000)})
    table = pd.DataFrame(rows)
    if not table.empty:
        lines = ["# Kept agents", "",
                 "The best evaluated checkpoint of each experiment and algorithm (highest win "
                 "rate against `expert`, then over every opponent), written by `bench report`. "
                 "Load one in Python with `benchmark.matches.agents.load_agent(PATH)`, or play "
                 "it: `bench play --scenario fig9c --red agent:reports/agents/<agent> "
                 "--blue expert`.", "", to_markdown(table), ""]
        write_atomic(out / "README.md", "\n".join(lines))
    return table


__all__ = ["keep_agents", "ranked_checkpoints"]
