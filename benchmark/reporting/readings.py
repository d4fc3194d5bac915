"""Which reading of the game (``paper_configs/readings.yaml``) REPORT.md shows, and the
section that puts every stored reading's final win rates side by side.

The figures and tables of REPORT.md come from the runs of one reading, so that a figure
never mixes runs trained under different rules; the side-by-side table is where the
paper-literal reading and the default one meet.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from benchmark.experiments.configs import PAPER_READING, load_experiment, load_readings
from benchmark.reporting.ablations import percent_interval
from benchmark.reporting.results import Results, load_results
from benchmark.reporting.tables import to_markdown, win_rate_table, write_table

FIGURE_EXPERIMENTS: tuple[str, ...] = ("fig10", "fig11")
"""The experiments whose runs REPORT.md's figures draw (Fig. 12 replays Fig. 10's)."""


def stored_readings(results: Results) -> list[str]:
    """The readings some run of the figures' experiments was trained under, sorted."""
    runs = results.runs
    mine = runs[runs["experiment"].isin(FIGURE_EXPERIMENTS)] if not runs.empty else runs
    return sorted({str(r) for r in mine["reading"].dropna()}) if not mine.empty else []


def report_reading(results: Results, requested: str | None = None) -> str:
    """The reading REPORT.md's figures show: ``requested`` when given; else the figures'
    experiments' own (``reading:`` of fig10.yaml) when any of its runs is stored or none
    is, else the paper-literal one when stored, else the first stored (by name)."""
    if requested is not None:
        return requested
    own = load_experiment("fig10").reading
    stored = stored_readings(results)
    if own in stored or not stored:
        return own
    return PAPER_READING if PAPER_READING in stored else stored[0]


def reading_line(reading: str) -> str:
    """One line naming the reading and what it is."""
    readings = load_readings()
    description = (" ".join(readings[reading].description.split()) if reading in readings
                   else "not in paper_configs/readings.yaml")
    return (f"Reading of the game: `{reading}` ({description}; "
            "paper_configs/readings.yaml).")


def side_by_side(roots: Sequence[Path], readings: Sequence[str]) -> pd.DataFrame:
    """Final win rates (``tables.win_rate_table``) of the figures' runs under every reading,
    one row per reading, experiment, posture, algorithm and opponent (what
    ``tables/readings.csv`` holds)."""
    frames = []
    for reading in readings:
        table = win_rate_table(load_results(roots, reading=reading))
        table = table[table["experiment"].isin(FIGURE_EXPERIMENTS)] if not table.empty else table
        if not table.empty:
            frames.append(table.assign(reading=reading))
    if not frames:
        return pd.DataFrame()
    frame = pd.concat(frames, ignore_index=True)
    return frame[["reading", *[c for c in frame.columns if c != "reading"]]]


def side_by_side_view(frame: pd.DataFrame, readings: Sequence[str]) -> pd.DataFrame:
    """:func:`side_by_side` as REPORT.md shows it: one row per experiment, posture,
    algorithm and opponent, a column of win % [95 % interval] and one of seeds per reading."""
    keys = ["experiment", "scenario", "algo", "opponent"]
    rows: dict[tuple, dict[str, object]] = {}
    for record in frame.itertuples(index=False):
        row = rows.setdefault(tuple(getattr(record, k) for k in keys),
                              dict(zip(keys, (getattr(record, k) for k in keys), strict=True)))
        row[f"win % ({record.reading})"] = percent_interval(record.mean, record.ci_low,
                                                           record.ci_high)
        row[f"seeds ({record.reading})"] = str(int(record.n_seeds))
    columns = [*keys, *(f"{kind} ({r})" for r in readings for kind in ("win %", "seeds"))]
    view = pd.DataFrame(list(rows.values()), columns=columns)
    return view.fillna("–")


def readings_section(roots: Sequence[Path], results: Results, shown: str,
                     tables: Path | None = None) -> list[str]:
    """REPORT.md's section on the readings: which one the figures show, and every stored
    reading's final win rates beside each other (also written as ``tables/readings.csv``
    when ``tables`` is given)."""
    stored = stored_readings(results)
    lines = ["## Readings side by side", "",
             f"The figures and tables above show the `{shown}` reading's runs only. "
             "Final win % of every reading stored under the runs roots (mean over seeds of "
             "each seed's final win rate, 95 % bootstrap interval over seeds):", ""]
    others = [r for r in stored if r != shown]
    if not others:
        lines += [f"Only the `{shown}` reading's runs are stored; "
                  "`bench reproduce fig10 fig11 --reading NAME` trains another's "
                  f"({', '.join(f'`{n}`' for n in load_readings() if n != shown)}).", ""]
        return lines
    order = [shown, *others]
    table = side_by_side(roots, order)
    if table.empty:
        return lines + ["Missing: no evaluated runs.", ""]
    if tables is not None:
        write_table(table, tables, "readings")
        lines += ["[CSV](tables/readings.csv)", ""]
    return lines + [to_markdown(side_by_side_view(table, order)), ""]


__all__ = ["FIGURE_EXPERIMENTS", "readings_section", "report_reading", "side_by_side",
           "side_by_side_view", "stored_readings"]
