"""``bench reproduce fig10 fig11 fig12``: every run of the paper's experiments, then the report.

The experiments expand into runs (algorithm x scenario x seed); each run trains and then
evaluates its checkpoints in its own worker process (``--jobs`` at a time, a fresh process
per run so that no run depends on what ran before it in the same interpreter). Re-running
skips what is finished: a trained run is not trained again, an evaluated checkpoint is not
evaluated again, and an unfinished run starts over. Every file is written atomically, so a
kill at any moment loses at most the runs in flight. At the end the figures, tables and
REPORT.md are rebuilt from what is stored (``bench report`` does only that step).
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import platform
import queue
import shlex
import sys
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from benchmark.messages import print_error
from benchmark.runs import RunPaths, read_json, write_json_atomic

# Rough cost per decision relative to DQN, used only to start the longest runs first.
_COST_ORDER = {"lstm_dqn_her": 4.0, "lstm_dqn": 3.5, "ddqn": 2.0, "dueling_dqn": 1.2, "dqn": 1.0}


@dataclass(frozen=True)
class PlannedRun:
    """One run of an experiment, with its resolved config and directory."""

    config: dict[str, Any]
    paths: RunPaths

    @property
    def label(self) -> str:
        c = self.config
        return f"{c['experiment']} {c['algo']} {c['scenario']} seed {c['seed']}"

    @property
    def finished(self) -> bool:
        return self.paths.train_done.is_file() and self.paths.eval_done.is_file()


def plan_runs(experiments: Sequence[str], profile_name: str, seeds: Sequence[int] | None,
              runs_root: Path, overrides: dict[str, Any] | None = None,
              params: Mapping[str, Mapping[str, Any]] | None = None) -> list[PlannedRun]:
    """The runs the named experiments need, each once, longest first.

    ``params`` maps an algorithm to its tuned overrides (``--params`` files); ``overrides``
    (``--set``) apply to every run and win over them.

    An experiment with ``uses`` (Fig. 12) adds the runs it draws on from the other one.
    A finished run stored under a different config is an error (see
    :func:`benchmark.train.check_stored_config`), never silently mixed in.
    """
    from benchmark.configs import (
        Experiment,
        load_experiment,
        load_hyperparams,
        load_profile,
        resolve_run,
    )
    from benchmark.train import check_stored_config

    profile = load_profile(profile_name)
    hyperparams = load_hyperparams()
    seeds = list(seeds) if seeds else list(profile.seeds)
    wanted: dict[tuple[str, str, str, int], Experiment] = {}
    for name in experiments:
        experiment = load_experiment(name)
        if isinstance(experiment, Experiment):
            pairs = [(experiment, a, s)
                     for a in experiment.algorithms for s in experiment.scenarios]
        else:
            source = load_experiment(experiment.uses.experiment)
            assert isinstance(source, Experiment)
            pairs = [(source, a, s) for a in experiment.uses.algorithms
                     for s in experiment.uses.scenarios]
        for source, algo, scenario in pairs:
            for seed in seeds:
                wanted.setdefault((source.name, algo, scenario, int(seed)), source)
    planned = []
    for (_, algo, scenario, seed), experiment in wanted.items():
        tuned = dict((params or {}).get(algo, {}))
        config = resolve_run(experiment, algo, scenario, seed, profile_name, profile,
                             hyperparams, {**tuned, **(overrides or {})})
        paths = RunPaths.of_config(runs_root, config)
        check_stored_config(config, paths)
        planned.append(PlannedRun(config, paths))
    planned.sort(key=lambda r: (-_COST_ORDER.get(r.config["algo"], 1.0), r.label))
    return planned


def execute_run(config: dict[str, Any], root: str, messages: Any = None) -> dict[str, Any]:
    """Train and evaluate one run (in a worker process); returns its one-line summary data.

    ``messages`` is a queue receiving ``(label, phase, done, total)`` progress tuples.
    """
    import torch as th

    from benchmark.evaluate import evaluate_run
    from benchmark.train import summarise_episodes, train_run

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


def machine_description() -> dict[str, Any]:
    """What the runs ran on, for REPORT.md and perf.md."""
    import numpy
    import torch as th

    from benchmark.machine import cpu_model
    from benchmark.portable_kernels import kernel_settings

    kernels = {key: value for key, value in kernel_settings().items() if value is not None}
    return {
        "cpu": cpu_model(),
        **({"kernel_settings": kernels} if kernels else {}),  # only where a user set them
        "logical_cpus": os.cpu_count(),
        "gpu": th.cuda.get_device_name(0) if th.cuda.is_available() else None,
        "python": platform.python_version(),
        "torch": th.__version__,
        "numpy": numpy.__version__,
        "platform": platform.platform(),
    }


def write_manifest(runs_root: Path, args: argparse.Namespace, seeds: list[int],
                   started: str, wall_s: float, results: list[dict[str, Any]],
                   failed: list[str]) -> dict[str, Any]:
    """``<runs>/manifest.json``: how the stored results were produced (read by the report)."""
    path = runs_root / "manifest.json"
    previous = read_json(path) if path.is_file() else {}
    per_run = dict(previous.get("runs", {}))
    for result in results:
        per_run[result["label"]] = {k: result[k] for k in ("train_wall_s", "eval_wall_s",
                                                            "timesteps", "root")}
    # Runs of earlier invocations stay stored, so the manifest names all of them.
    seeds = sorted({*previous.get("seeds", []), *seeds})
    experiments = list(dict.fromkeys([*previous.get("experiments", []), *args.experiments]))
    history = list(previous.get("invocations", []))
    executor = getattr(args, "executor", "local")
    history.append({"command": args.command_line, "started_utc": started, "wall_s": wall_s,
                    "runs_finished": len(results), "runs_failed": failed,
                    "executor": executor, "address": getattr(args, "address", None)})
    manifest = {
        "profile": args.profile,
        "seeds": seeds,
        "experiments": experiments,
        "jobs": args.jobs,
        "executor": executor,
        "command": f"bench reproduce {' '.join(experiments)} --profile {args.profile} "
                   f"--seeds {' '.join(str(s) for s in seeds)} --jobs {args.jobs}",
        "started_utc": history[0]["started_utc"],
        "finished_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "wall_s": sum(item["wall_s"] for item in history),
        "machine": machine_description(),
        "runs": per_run,
        "invocations": history,
    }
    write_json_atomic(path, manifest)
    return manifest


# -- CLI -------------------------------------------------------------------------------------
def add_arguments(parser: argparse.ArgumentParser) -> None:
    from benchmark.configs import list_experiments

    parser.add_argument("experiments", nargs="+", choices=list_experiments(),
                        help="experiments to reproduce (paper_configs/experiments/)")
    parser.add_argument("--profile", default="quick",
                        help="budget profile of paper_configs/profiles.yaml (default quick)")
    parser.add_argument("--seeds", type=int, nargs="+", default=None,
                        help="seeds (default: the profile's)")
    parser.add_argument("--jobs", type=int, default=2,
                        help="runs in parallel (default 2); with --executor ray, runs in "
                             "flight on the cluster, one CPU each")
    parser.add_argument("--executor", choices=("local", "ray"), default="local",
                        help="local: a process pool on this machine (default); ray: one task "
                             "per run on the Ray cluster at --address (pip install "
                             "'tzsg3d[ray]')")
    parser.add_argument("--address", default=None,
                        help="Ray cluster address for --executor ray: HOST:PORT, "
                             "ray://HOST:PORT, or auto")
    parser.add_argument("--out", type=Path, default=Path("reports"),
                        help="where figures, tables and REPORT.md go (default reports/)")
    parser.add_argument("--runs", type=Path, default=Path("runs"),
                        help="root of the run directories (default runs/)")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help="override for every run (as bench train)")
    parser.add_argument("--params", type=Path, action="append", default=[], metavar="FILE",
                        help="tuned values of one algorithm (bench tune --best), applied to "
                             "its runs; repeatable, one file per algorithm; --set wins")
    parser.add_argument("--no-report", action="store_true",
                        help="train and evaluate only; build the report later with bench report")


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from benchmark.configs import ConfigError, load_profile, parse_overrides
    from benchmark.params_file import overrides_by_algorithm
    from benchmark.ray_executor import ExecutorError, check_ray_arguments

    console = Console(highlight=False)
    args.command_line = shlex.join(["bench", *sys.argv[1:]])
    if args.jobs < 1:
        print_error(console, f"--jobs must be at least 1, got {args.jobs}")
        return 2
    try:
        check_ray_arguments(args.executor, args.address)
    except ExecutorError as error:
        print_error(console, error)
        return 2
    try:
        seeds = list(args.seeds) if args.seeds else list(load_profile(args.profile).seeds)
        planned = plan_runs(args.experiments, args.profile, seeds, args.runs,
                            parse_overrides(args.overrides),
                            overrides_by_algorithm(args.params))
    except ConfigError as error:
        print_error(console, error)
        return 2
    started = datetime.now(UTC).isoformat(timespec="seconds")
    clock = time.perf_counter()
    todo = [r for r in planned if not r.finished]
    console.print(f"{len(planned)} runs ({len(planned) - len(todo)} already finished), "
                  f"profile {args.profile}, seeds {seeds}, {args.jobs} job(s)")
    try:
        results, failed = execute_planned(todo, args.jobs, console, args.executor, args.address)
    except ExecutorError as error:  # the cluster at --address cannot be reached
        print_error(console, error)
        return 2
    wall = time.perf_counter() - clock
    write_manifest(args.runs, args, seeds, started, wall, results, failed)
    if failed:
        console.print(f"[red]{len(failed)} run(s) failed:[/red] {', '.join(failed)}")
    if not args.no_report:
        from benchmark.report import build_report

        report = build_report(args.runs, args.out)
        console.print(f"report: {report}")
    return 1 if failed else 0


def execute_planned(todo: list[PlannedRun], jobs: int, console: Any, executor: str = "local",
                    address: str | None = None) -> tuple[list[dict], list[str]]:
    """Run ``todo`` with rich progress bars; one summary line per finished run."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    results: list[dict[str, Any]] = []
    failed: list[str] = []
    if not todo:
        return results, failed
    columns = ("{task.description}", BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=console) as bars:
        overall = bars.add_task("runs", total=len(todo))
        per_run: dict[str, Any] = {}

        def on_message(label: str, phase: str, done: int, total: int) -> None:
            key = label
            if key not in per_run:
                per_run[key] = bars.add_task(f"{label} ({phase})", total=total)
            bars.update(per_run[key], description=f"{label} ({phase})", completed=done,
                        total=total)

        def on_finished(run: PlannedRun, result: dict[str, Any] | None, error: Exception | None,
                        ) -> None:
            if run.label in per_run:
                bars.remove_task(per_run.pop(run.label))
            bars.advance(overall)
            if error is not None:
                failed.append(run.label)
                bars.console.print(f"[red]FAILED[/red] {run.label}: {error!r}")
                return
            assert result is not None
            results.append(result)
            bars.console.print(
                f"done {run.label}: {result['timesteps']} steps, train "
                f"{result['train_wall_s']:.0f} s, eval {result['eval_wall_s']:.0f} s; "
                f"{result['summary']}; {result['final']}")

        if executor == "ray":
            from benchmark.ray_executor import execute_on_ray

            assert address is not None
            execute_on_ray(todo, jobs, address, on_message, on_finished)
            return results, failed
        if jobs == 1:
            for run in todo:
                try:
                    result = execute_run(run.config, str(run.paths.root), _Inline(on_message))
                except Exception as error:  # a failed run must not stop the others
                    on_finished(run, None, error)
                else:
                    on_finished(run, result, None)
            return results, failed
        _execute_pool(todo, jobs, on_message, on_finished)
    return results, failed


class _Inline:
    """A queue-like sink that updates the bars directly (``--jobs 1``)."""

    def __init__(self, callback: Any) -> None:
        self.callback = callback

    def put(self, item: tuple[str, str, int, int]) -> None:
        self.callback(*item)


def _execute_pool(todo: list[PlannedRun], jobs: int, on_message: Any, on_finished: Any) -> None:
    context = multiprocessing.get_context("spawn")
    with context.Manager() as manager:
        messages = manager.Queue()
        pool = ProcessPoolExecutor(max_workers=jobs, mp_context=context, max_tasks_per_child=1)
        try:
            futures: dict[Future, PlannedRun] = {
                pool.submit(execute_run, run.config, str(run.paths.root), messages): run
                for run in todo
            }
            pending = set(futures)
            while pending:
                _drain(messages, on_message, timeout=0.2)
                for future in [f for f in pending if f.done()]:
                    pending.discard(future)
                    _drain(messages, on_message, timeout=0.0)
                    error = future.exception()
                    on_finished(futures[future], None if error else future.result(), error)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _drain(messages: Any, on_message: Any, timeout: float) -> None:
    try:
        item = messages.get(timeout=timeout) if timeout > 0 else messages.get_nowait()
    except queue.Empty:
        return
    on_message(*item)
    while True:
        try:
            on_message(*messages.get_nowait())
        except queue.Empty:
            return
