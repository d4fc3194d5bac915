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
AGENT_COLUMNS: tuple[str, ...] = ("agent", "algo", "scenario", "seed", "decisions",
                                  "acting network", "win vs expert",
                                  "mean win, every opponent", "size (kB)")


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
    ``<experiment>/<algo>/`` and write ``out/README.md`` listing every agent kept there
    (:func:`agents_index`); returns the rows of the agents this call kept.

    A checkpoint no longer on disk (results kept without their models) is passed over,
    unless it is the agent already kept there: that one stays, so a report built from
    committed results keeps the agents an earlier report exported from full runs."""
    out = Path(out)
    paths = {(r.experiment, r.algo, r.scenario, int(r.seed)): Path(r.path)
             for r in results.runs.itertuples()}
    kept: list[Path] = []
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
        kept.append(target)
    table = agents_index(out)
    if not table.empty:
        lines = ["# Kept agents", "",
                 "The best evaluated checkpoint of each experiment and algorithm (highest win "
                 "rate against `expert`, then over every opponent), written by `bench report`. "
                 "Load one in Python with `benchmark.matches.agents.load_agent(PATH)`, or play "
                 "it: `bench play --scenario fig9c --red agent:reports/agents/<agent> "
                 "--blue expert`.", "", to_markdown(table), ""]
        write_atomic(out / "README.md", "\n".join(lines))
    return table[table["agent"].isin({_name(out, path) for path in kept})].reset_index(
        drop=True)


def agents_index(out: Path | str) -> pd.DataFrame:
    """One row per agent directory under ``out`` (``<experiment>/<algo>/``), kept by this
    report or an earlier one (a report of some experiments keeps the others' rows), with
    the win rates of the checkpoint's stored evaluation."""
    out = Path(out)
    rows = []
    for info_path in sorted(out.glob(f"*/*/{AGENT_FILE}")):
        directory = info_path.parent
        if not (directory / MODEL_FILE).is_file():
            continue
        info = read_json(info_path)
        opponents = (info.get("evaluation") or {}).get("opponents", {})
        rounds = (info.get("evaluation") or {}).get("rounds")
        rates = {name: result["wins"] / rounds for name, result in opponents.items()
                 if rounds}
        rows.append({"agent": _name(out, directory), "algo": info["algo"],
                     "scenario": info["scenario"], "seed": int(info["seed"]),
                     "decisions": int(info["timesteps"]),
                     "acting network": info.get("network", "online"),  # unset before the key
                     "win vs expert": rates.get(SELECTION_OPPONENT),
                     "mean win, every opponent": (sum(rates.values()) / len(rates)
                                                  if rates else None),
                     "size (kB)": round((directory / MODEL_FILE).stat().st_size / 1000)})
    return pd.DataFrame(rows, columns=AGENT_COLUMNS)


def _name(out: Path, directory: Path) -> str:
    return directory.relative_to(out).as_posix()


__all__ = ["agents_index", "keep_agents", "ranked_checkpoints"]
