"""``keep_checkpoints: best_and_last``: the same numbers as keeping every checkpoint, with
only the best and the last left on disk."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from benchmark.experiments.configs import (
    Experiment,
    load_experiment,
    load_hyperparams,
    load_profile,
    parse_overrides,
    resolve_run,
)
from benchmark.experiments.evaluation import evaluate_run, selection_key
from benchmark.experiments.runs import RunPaths, read_json
from benchmark.experiments.training import check_stored_config, train_run
from benchmark.perf.reproduce import run_costs

TINY = ["timesteps=500", "checkpoint_every=100", "learning_starts=50", "batch_size=8",
        "buffer_size=2000", "evaluation.rounds=4", "evaluation.opponents=[expert, random]"]
NETWORKS = {
    "dqn": ["policy_kwargs.net_arch=[16]"],
    "lstm_dqn_her": ["lstm_hidden_size=8", "fc_before=[8]", "fc_after=[8]",
                     "sequence_length=10", "train_freq=50"],
}


def _run(root: Path, algo: str, keep: str) -> RunPaths:
    experiment = load_experiment("fig11")
    assert isinstance(experiment, Experiment)
    overrides = parse_overrides([*TINY, *NETWORKS[algo], f"keep_checkpoints={keep}"])
    config = resolve_run(experiment, algo, "fig9c", 0, "smoke", load_profile("smoke"),
                         load_hyperparams(), overrides, reading="paper")
    paths = RunPaths.of_config(root, config)
    train_run(config, paths)
    evaluate_run(paths)
    return paths


@pytest.mark.parametrize("algo", ["dqn"])  # the recurrent ones draw from the same generators
def test_pruned_runs_give_the_numbers_of_kept_ones(algo: str, tmp_path: Path) -> None:
    kept = _run(tmp_path / "all", algo, "all")
    pruned = _run(tmp_path / "pruned", algo, "best_and_last")
    assert pd.read_csv(kept.episodes_csv).equals(pd.read_csv(pruned.episodes_csv))
    assert kept.evaluations() == pruned.evaluations()
    assert len(pruned.evaluations()) == 5
    steps = [step for step, _ in pruned.checkpoints()]
    best = max(selection_key(r, "expert") for r in kept.evaluations())[2]
    assert steps == sorted({best, 500})
    for step, path in kept.checkpoints():  # the kept models are the same bytes' worth
        if step in steps:
            assert path.stat().st_size == pruned.checkpoint(step).stat().st_size
    assert read_json(pruned.eval_done)["checkpoints"] == 5
    assert read_json(pruned.train_done)["eval_s"] > 0.0
    assert read_json(kept.train_done)["eval_s"] == 0.0
    # `bench perf reproduce` charges the evaluation to every evaluated checkpoint
    for root in ("all", "pruned"):
        assert run_costs(tmp_path / root)["checkpoints"].tolist() == [5]


def test_retention_is_not_a_difference_between_configs(tmp_path: Path) -> None:
    """A finished run kept whole is not refused when re-planned under best_and_last."""
    kept = _run(tmp_path, "dqn", "all")
    experiment = load_experiment("fig11")
    assert isinstance(experiment, Experiment)
    overrides = parse_overrides([*TINY, *NETWORKS["dqn"], "keep_checkpoints=best_and_last"])
    config = resolve_run(experiment, "dqn", "fig9c", 0, "smoke", load_profile("smoke"),
                         load_hyperparams(), overrides, reading="paper")
    check_stored_config(config, kept)
    assert load_profile("paper").keep_checkpoints == "best_and_last"
    assert load_profile("quick").keep_checkpoints == "all"
