"""``bench export`` and reports read from several runs roots: results that accumulate.

A tiny real run (DQN, 600 decisions, three checkpoints, evaluated) is exported; the copy
holds what ``bench report`` reads and nothing more (the best and last models with
``--models``), and a report over the runs root and the exported results together reads
each run once, from wherever it is finished.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd
import pytest

from benchmark.cli import main
from benchmark.experiments.configs import (
    Experiment,
    load_experiment,
    load_hyperparams,
    load_profile,
    parse_overrides,
    resolve_run,
)
from benchmark.experiments.evaluation import evaluate_run, selection_key
from benchmark.experiments.export import export_runs, merged_manifest
from benchmark.experiments.retention import kept_checkpoints
from benchmark.experiments.runs import RunPaths, read_json, write_json_atomic
from benchmark.experiments.training import train_run
from benchmark.reporting.results import load_results

TINY = ["timesteps=600", "checkpoint_every=200", "learning_starts=100", "batch_size=16",
        "policy_kwargs.net_arch=[16]", "evaluation.rounds=3"]


@pytest.fixture(scope="module")
def runs_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("runs")
    experiment = load_experiment("fig11")
    assert isinstance(experiment, Experiment)
    for seed in (0, 1):
        config = resolve_run(experiment, "dqn", "fig9c", seed, "smoke", load_profile("smoke"),
                             load_hyperparams(), parse_overrides(TINY), reading="paper")
        run = RunPaths.of_config(root, config)
        train_run(config, run)
        evaluate_run(run, ["expert", "straight"], rounds=3)
        write_json_atomic(run.eval_done, {"evaluations": len(run.evaluations())})
    write_json_atomic(root / "manifest.json", {"profile": "smoke", "seeds": [0, 1]})
    return root


def _runs(root: Path) -> list[RunPaths]:
    return [RunPaths(p) for p in sorted(root.glob("*/*/*/seed_*"))]


def test_export_copies_the_results_and_only_the_kept_models(runs_root: Path,
                                                            tmp_path: Path) -> None:
    out = tmp_path / "results"
    assert main(["export", str(out), "--runs", str(runs_root)]) == 0
    for source, copy in zip(_runs(runs_root), _runs(out), strict=True):
        assert copy.root.relative_to(out) == source.root.relative_to(runs_root)
        assert copy.evaluations() == source.evaluations()
        assert copy.config.read_text() == source.config.read_text()
        pd.testing.assert_frame_equal(pd.read_csv(copy.episodes_csv),
                                      pd.read_csv(source.episodes_csv))
        assert copy.checkpoints() == []  # results only: no model
        assert sorted(p.name for p in copy.checkpoints_dir.glob("*.json")) == sorted(
            p.name for p in source.checkpoints_dir.glob("*.json"))
        assert not copy.tb_dir.exists()
    assert (out / "manifest.json").is_file()

    with_models = tmp_path / "with_models"
    assert main(["export", str(with_models), "--runs", str(runs_root), "--models"]) == 0
    for source, copy in zip(_runs(runs_root), _runs(with_models), strict=True):
        best = max(source.evaluations(), key=lambda e: selection_key(e))["timesteps"]
        kept = [step for step, _ in copy.checkpoints()]
        assert kept == kept_checkpoints(source) == sorted({int(best), 600})
        assert copy.checkpoint(600).read_bytes() == source.checkpoint(600).read_bytes()


def test_a_report_reads_several_roots_each_run_once(runs_root: Path, tmp_path: Path) -> None:
    exported = tmp_path / "results"
    export_runs(runs_root, exported)
    here = tmp_path / "here"
    shutil.copytree(runs_root, here)
    unfinished = _runs(here)[0]
    unfinished.eval_done.unlink()  # cut short here; finished in the exported results
    for path in unfinished.eval_dir.glob("*.json"):
        path.unlink()
    both = load_results([here, exported])
    alone = load_results(runs_root)
    assert len(both.runs) == len(alone.runs) == 2 and both.runs["evaluated"].all()
    pd.testing.assert_frame_equal(both.evaluations, alone.evaluations)
    assert set(both.runs["path"]) == {str(unfinished.root).replace(str(here), str(exported)),
                                      str(_runs(here)[1].root)}
    assert both.manifest == {"profile": "smoke", "seeds": [0, 1]}
    # only here, unfinished: the run is read from here and counts as not evaluated
    assert not load_results([here]).runs["evaluated"].all()


def test_an_export_into_committed_results_keeps_their_manifest_runs(tmp_path: Path) -> None:
    """Results exported on two days into one folder: the manifest lists the runs of both,
    the union of their seeds and experiments, and the newest export's own keys."""
    source, out = tmp_path / "runs", tmp_path / "results"
    committed = {"profile": "ablation", "seeds": [0, 1], "experiments": ["ablations"],
                 "started_utc": "day 1", "invocations": [{"day": 1}],
                 "runs": {"a seed 0": {"timesteps": 1}, "b seed 0": {"timesteps": 1}}}
    new = {"profile": "ablation", "seeds": [1, 2], "experiments": ["ablations"],
           "started_utc": "day 2", "invocations": [{"day": 1}, {"day": 2}],
           "runs": {"b seed 0": {"timesteps": 2}, "c seed 0": {"timesteps": 2}}}
    assert merged_manifest(committed, new) == {
        "profile": "ablation", "seeds": [0, 1, 2], "experiments": ["ablations"],
        "started_utc": "day 2", "invocations": [{"day": 1}, {"day": 2}],
        "runs": {"a seed 0": {"timesteps": 1}, "b seed 0": {"timesteps": 2},
                 "c seed 0": {"timesteps": 2}}}
    run = RunPaths(source / "fig11" / "dqn" / "fig9c" / "seed_0")
    run.eval_dir.mkdir(parents=True)
    for marker in (run.train_done, run.eval_done):
        write_json_atomic(marker, {})
    write_json_atomic(source / "manifest.json", new)
    out.mkdir()
    write_json_atomic(out / "manifest.json", committed)
    assert len(export_runs(source, out)) == 1
    assert read_json(out / "manifest.json") == merged_manifest(committed, new)
