"""Checkpoints that do not pile up: each evaluated as it is written, and only the best and
the last kept on disk (``keep_checkpoints: best_and_last``, the ``paper`` profile).

The evaluation runs inside the training process, on a model loaded from the checkpoint just
written; loading a model reseeds Python's, NumPy's and torch's global generators (SB3's
``_setup_model``), which training draws from (exploration, replay sampling), so their states
are saved before and restored after: a run gives the same numbers whether its checkpoints
are kept and evaluated afterwards or evaluated as they come and pruned.
"""

from __future__ import annotations

import random
import time
from collections.abc import Callable

import numpy as np
import torch

from benchmark.experiments.evaluation import evaluate_checkpoint, selection_key
from benchmark.experiments.runs import RunPaths, write_json_atomic


def kept_checkpoints(run: RunPaths) -> list[int]:
    """The steps of the last checkpoint of ``run`` whose model is on disk and of the best
    evaluated one (``selection_key``), in order: what retention keeps and export copies."""
    stored = run.checkpoints()
    if not stored:
        return []
    opponent = _selection_opponent(run)
    ranked = [(selection_key(record, opponent), int(record["timesteps"]))
              for record in run.evaluations()
              if run.checkpoint(int(record["timesteps"])).is_file()]
    ranked = [(key, step) for key, step in ranked if key is not None]
    keep = {stored[-1][0]}
    if ranked:
        keep.add(max(ranked)[1])
    return sorted(keep)


def prune_checkpoints(run: RunPaths) -> list[int]:
    """Delete every checkpoint of ``run`` but the last and the best evaluated one (their
    ``.json`` and evaluations stay); returns the steps deleted."""
    stored = run.checkpoints()
    if len(stored) <= 1:
        return []
    keep = set(kept_checkpoints(run))
    deleted = []
    for step, path in stored:
        if step not in keep:
            path.unlink()
            deleted.append(step)
    return deleted


def _selection_opponent(run: RunPaths) -> str:
    opponents = run.load_config().evaluation.opponents
    return "expert" if "expert" in opponents else opponents[0]


def evaluate_in_training(run: RunPaths, timesteps: int) -> dict:
    """Evaluate the checkpoint just written (into ``eval/``) without moving the global
    generators the training process draws from; returns the record."""
    # the legacy global generator is what SB3 draws from and what loading reseeds
    states = (random.getstate(), np.random.get_state(), torch.get_rng_state())  # noqa: NPY002
    try:
        record = evaluate_checkpoint(run, run.checkpoint(timesteps))
    finally:
        random.setstate(states[0])
        np.random.set_state(states[1])  # noqa: NPY002
        torch.set_rng_state(states[2])
    write_json_atomic(run.evaluation(timesteps), record)
    return record


class EvaluateAndPrune:
    """An ``on_checkpoint`` hook for ``train_run``: evaluate the new checkpoint (written to
    ``eval/``), then prune; ``seconds`` adds up the time it took."""

    def __init__(self, run: RunPaths, then: Callable[[int], None] | None = None) -> None:
        self.run = run
        self.then = then
        self.seconds = 0.0

    def __call__(self, timesteps: int) -> None:
        start = time.perf_counter()
        evaluate_in_training(self.run, timesteps)
        prune_checkpoints(self.run)
        self.seconds += time.perf_counter() - start
        if self.then is not None:
            self.then(timesteps)
