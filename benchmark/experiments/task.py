"""One planned run as a unit of work: train it, evaluate its checkpoints, summarise it.

:func:`execute_run` is what every executor runs for a run, the local process pool
(:mod:`.execution`) and a Ray task (:mod:`.ray_executor`) alike, so a run's results do not
depend on where it was executed.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import torch as th

from benchmark.experiments.configs import RunConfig
from benchmark.experiments.evaluation import evaluate_run
from benchmark.experiments.planning import PlannedRun
from benchmark.experiments.runs import RunPaths, read_json
from benchmark.experiments.training import summarise_episodes, train_run


def execute_run(config: RunConfig, root: str, messages: Any = None) -> dict[str, Any]:
    """Train and evaluate one run (in a worker process); returns its one-line summary data.

    ``messages`` is a queue receiving ``(label, phase, done, total)`` progress tuples.
    """


    th.set_num_threads(1)
    paths = RunPaths(Path(root))
    label = PlannedRun(config, paths).label
    parent = os.getppid()

    def report(phase: str) -> Any:
        if messages is None:
            return None

        def send(done: int, total: int) -> None:
            if os.getppid() != parent:  # `bench reproduce` was killed: stop, write nothing more
                os._exit(1)
            messages.put((label, phase, int(done), int(total)))

        return send

    trained = train_run(config, paths, report("train"))
    evaluate_run(paths, progress=report("evaluate"))
    evaluated = read_json(paths.eval_done) if paths.eval_done.is_file() else {}
    return {
        "label": label,
        "root": str(paths.root),
        "train_wall_s": trained["wall_s"],
        "eval_wall_s": evaluated.get("wall_s", 0.0),
        "timesteps": trained["timesteps"],
        "summary": summarise_episodes(paths),
        "final": _final_wins(paths),
    }


def _final_wins(paths: RunPaths) -> str:
    evaluations = paths.evaluations()
    if not evaluations:
        return ""
    last = evaluations[-1]
    parts = [f"{name} {score['wins']}/{last['rounds']}"
             for name, score in last["opponents"].items()]
    return "last checkpoint wins: " + ", ".join(parts)
