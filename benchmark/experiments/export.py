"""A finished run's results, small enough to commit (``bench export``).

A run directory holds everything training wrote; what ``bench report`` reads is its
config, episode log, ``train_done.json``, checkpoint metadata and evaluations, a few
hundred kB at paper scale. ``export_run`` copies those (and, with ``models``, the best and
the last checkpoint: the agents worth keeping) into the same layout under another root, so
results from several machines and days can be committed side by side and read back with
``bench report --runs runs RESULTS...``.
"""

from __future__ import annotations

import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from benchmark.experiments.retention import kept_checkpoints
from benchmark.experiments.runs import RunPaths, read_json, write_json_atomic
from envs.files import write_file_atomic

RESULT_FILES: tuple[str, ...] = ("config.json", "episodes.csv", "train_done.json",
                                 "eval_done.json")
"""Files of the run directory itself that an export copies (``eval/`` and the checkpoints'
``.json`` metadata come with them)."""


def finished_runs(root: Path | str, groups: Sequence[str] | None = None) -> list[RunPaths]:
    """Every trained and evaluated run under ``root``, in directory order; ``groups``
    keeps only the runs of these experiment directories (``fig11``, ``ablations.paper``)."""
    found = []
    for path in sorted(Path(root).glob("*/*/*/seed_*")):
        run = RunPaths(path)
        if groups is not None and path.parts[-4] not in groups:
            continue
        if run.finished:
            found.append(run)
    return found


def _copy(source: Path, target: Path) -> None:
    target.parent.mkdir(parents=True, exist_ok=True)
    write_file_atomic(target, lambda tmp: shutil.copyfile(source, tmp))


def export_run(run: RunPaths, target: Path | str, models: bool = False) -> RunPaths:
    """Copy ``run``'s results into ``target`` (a run directory); returns its paths.
    Every file is written atomically, so an interrupted export leaves whole files."""
    out = RunPaths(Path(target))
    for name in RESULT_FILES:
        source = run.root / name
        if source.is_file():
            _copy(source, out.root / name)
    for source in sorted(run.eval_dir.glob("step_*.json")):
        _copy(source, out.eval_dir / source.name)
    for source in sorted(run.checkpoints_dir.glob("step_*.json")):
        _copy(source, out.checkpoints_dir / source.name)
    if models:
        for step in kept_checkpoints(run):
            _copy(run.checkpoint(step), out.checkpoint(step))
    return out


def export_checkpoints(root: Path | str, out: Path | str,
                       checkpoints: Sequence[Path | str]) -> list[Path]:
    """Copy these model files of runs under ``root`` to the same relative paths under
    ``out`` (a run's results are :func:`export_run`'s); returns the copies."""
    root, out = Path(root).resolve(), Path(out)
    copies = []
    for checkpoint in checkpoints:
        source = Path(checkpoint).resolve()
        try:
            relative = source.relative_to(root)
        except ValueError:
            raise ValueError(f"checkpoint {checkpoint} is not under the runs root {root}") from None
        _copy(source, out / relative)
        copies.append(out / relative)
    return copies


def merged_manifest(committed: dict[str, Any], new: dict[str, Any]) -> dict[str, Any]:
    """One ``manifest.json`` for results exported on several days: the newest export's
    keys, the runs of both (the newest wins for a run in both), the union of their seeds
    and experiments (what a report plans the missing runs from) and every invocation."""
    merged = {**committed, **new}
    runs = {**(committed.get("runs") or {}), **(new.get("runs") or {})}
    if runs:
        merged["runs"] = runs
    for key in ("seeds", "experiments"):
        values = [*(committed.get(key) or []), *(new.get(key) or [])]
        if values:
            merged[key] = sorted(set(values), key=values.index)
    earlier = committed.get("invocations") or []
    invocations = [*earlier, *(i for i in new.get("invocations") or [] if i not in earlier)]
    if invocations:
        merged["invocations"] = invocations
    return merged


def export_runs(root: Path | str, out: Path | str, groups: Sequence[str] | None = None,
                models: bool = False) -> list[RunPaths]:
    """Export every finished run under ``root`` into ``out`` (same relative paths) and the
    root's ``manifest.json``, merged into the one already there (:func:`merged_manifest`);
    returns the exported runs."""
    root, out = Path(root), Path(out)
    exported = [export_run(run, out / run.root.relative_to(root), models)
                for run in finished_runs(root, groups)]
    manifest = root / "manifest.json"
    if exported and manifest.is_file():
        target = out / "manifest.json"
        committed = read_json(target) if target.is_file() else {}
        write_json_atomic(target, merged_manifest(committed, read_json(manifest)))
    return exported


__all__ = ["RESULT_FILES", "export_checkpoints", "export_run", "export_runs", "finished_runs",
           "merged_manifest"]
