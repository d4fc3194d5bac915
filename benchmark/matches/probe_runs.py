"""What the agent probes share: a run's last checkpoint, probes grouped by run group and
algorithm, and the interval cells of their reports."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from benchmark.experiments.export import finished_runs
from benchmark.experiments.runs import RunPaths, load_model
from benchmark.reporting.ablations import rate_interval, t_interval

Probe = TypeVar("Probe")
GroupKey = tuple[str, str]  # (run group, algorithm): the directories above a run's scenario
ProbedRun = tuple[RunPaths, int, Any]  # (run, checkpoint's decisions, probe)


def last_checkpoint(run: RunPaths) -> tuple[int, Any]:
    """The decisions and the model (on the CPU) of the run's last checkpoint on disk."""
    checkpoints = run.checkpoints()
    if not checkpoints:
        raise FileNotFoundError(f"{run.root}: no checkpoint on disk")
    timesteps, path = checkpoints[-1]
    return timesteps, load_model(run, path, device="cpu")


def probe_groups(runs_root: Path | str, groups: Sequence[str],
                 probe: Callable[[RunPaths], tuple[int, Probe]],
                 describe: Callable[[Probe], str], keep: Callable[[RunPaths], bool] | None = None,
                 what: str = "", progress: bool = True) -> dict[GroupKey, list[ProbedRun]]:
    """Every finished run of ``groups`` (those ``keep`` accepts, when given), probed, grouped
    by run group and algorithm in directory order. ``what`` names the runs kept, for the
    error when there is none; ``describe`` a probe, for the progress line."""
    runs = [run for run in finished_runs(runs_root, groups) if keep is None or keep(run)]
    if not runs:
        kept = f" {what}" if what else ""
        raise FileNotFoundError(f"no finished run{kept} in {', '.join(groups)} under {runs_root}")
    found: dict[GroupKey, list[ProbedRun]] = {}
    for run in runs:
        timesteps, result = probe(run)
        found.setdefault((run.root.parts[-4], run.root.parts[-3]), []).append(
            (run, timesteps, result))
        if progress:
            print(f"  {run.root} step {timesteps}: {describe(result)}", file=sys.stderr,
                  flush=True)
    return found


def interval_cell(values: Sequence[float], high_bound: float = np.inf,
                  low_bound: float = 0.0) -> str:
    """Mean over seeds with its Student-t 95 % interval, two decimals, the interval clipped
    to ``[low_bound, high_bound]`` (``low_bound=-inf`` for a signed quantity)."""
    return rate_interval(*t_interval(values), high_bound=high_bound, low_bound=low_bound)


__all__ = ["GroupKey", "ProbedRun", "interval_cell", "last_checkpoint", "probe_groups"]
