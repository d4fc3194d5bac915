"""Executing planned runs (``bench reproduce``): a local process pool or a Ray cluster.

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
import queue
import time
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

from benchmark.experiments.machine import machine_description
from benchmark.experiments.planning import PlannedRun
from benchmark.experiments.ray_executor import execute_on_ray
from benchmark.experiments.runs import read_json, write_json_atomic
from benchmark.experiments.task import execute_run


def write_manifest(runs_root: Path, args: argparse.Namespace, seeds: list[int],
                   started: str, wall_s: float, results: list[dict[str, Any]],
                   failed: list[str], status: str = "finished") -> dict[str, Any]:
    """``<runs>/manifest.json``: how the stored results were produced (read by the report).

    One invocation (``args.command_line`` started at ``started``) is one entry of
    ``invocations``; writing it again replaces that entry, so it can be kept current while
    the invocation runs (``status`` running, then finished or interrupted)."""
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
    entry = {"command": args.command_line, "started_utc": started, "wall_s": wall_s,
             "runs_finished": len(results), "runs_failed": list(failed), "status": status,
             "executor": executor, "address": getattr(args, "address", None)}
    if history and (history[-1].get("command"), history[-1].get("started_utc")) == (
            args.command_line, started):
        history[-1] = entry
    else:
        history.append(entry)
    manifest = {
        "profile": args.profile,
        "seeds": seeds,
        "experiments": experiments,
        "jobs": args.jobs,
        "executor": executor,
        "command": f"bench reproduce {' '.join(experiments)} --profile {args.profile} "
                   f"--seeds {' '.join(str(s) for s in seeds)} --jobs {args.jobs}"
                   + ("" if Path(runs_root) == Path("runs") else f" --runs {runs_root}"),
        "started_utc": history[0]["started_utc"],
        "finished_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "wall_s": sum(item["wall_s"] for item in history),
        "machine": machine_description(),
        "runs": per_run,
        "invocations": history,
    }
    write_json_atomic(path, manifest)
    return manifest


class ManifestRecorder:
    """Keeps ``<runs>/manifest.json`` current during one invocation of ``bench reproduce``.

    Called after every finished run and once at the end, so a kill loses no finished run's
    entry and the invocation stays listed with its status (running, finished, interrupted).
    """

    def __init__(self, runs_root: Path, args: argparse.Namespace, seeds: list[int],
                 started: str) -> None:
        self.runs_root, self.args, self.seeds, self.started = runs_root, args, seeds, started
        self.results: list[dict[str, Any]] = []  # as of the last call
        self.failed: list[str] = []
        self._clock = time.perf_counter()

    def __call__(self, results: list[dict[str, Any]], failed: list[str],
                 status: str = "running") -> dict[str, Any]:
        self.results, self.failed = results, failed
        return write_manifest(self.runs_root, self.args, self.seeds, self.started,
                              time.perf_counter() - self._clock, results, failed, status)


def execute_planned(todo: list[PlannedRun], jobs: int, console: Any, executor: str = "local",
                    address: str | None = None,
                    on_progress: Callable[[list[dict], list[str]], Any] | None = None,
                    ) -> tuple[list[dict], list[str]]:
    """Run ``todo`` with rich progress bars; one summary line per finished run, after which
    ``on_progress(results, failed)`` sees the runs finished and failed so far."""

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
            else:
                assert result is not None
                results.append(result)
                bars.console.print(
                    f"done {run.label}: {result['timesteps']} steps, train "
                    f"{result['train_wall_s']:.0f} s, eval {result['eval_wall_s']:.0f} s; "
                    f"{result['summary']}; {result['final']}")
            if on_progress is not None:
                on_progress(results, failed)

        if executor == "ray":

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
        futures: dict[Future, PlannedRun] = {}
        try:
            for run in todo:
                futures[pool.submit(execute_run, run.config, str(run.paths.root), messages)] = run
            pending = set(futures)
            while pending:
                _drain(messages, on_message, timeout=0.2)
                for future in [f for f in pending if f.done()]:
                    pending.discard(future)
                    _drain(messages, on_message, timeout=0.0)
                    error = future.exception()
                    on_finished(futures[future], None if error else future.result(), error)
        except BaseException:
            # Interrupted (Ctrl-C, SIGTERM): a run in flight starts over next time anyway, so
            # stop its worker now rather than wait for it or leave it writing on its own.
            for future in futures:
                future.cancel()  # the runs not yet handed to a worker
            _terminate_workers(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _terminate_workers(pool: ProcessPoolExecutor, timeout_s: float = 30.0) -> None:
    """Terminate the pool's workers until its management thread is done (it ends once it
    finds the pool broken). With ``max_tasks_per_child`` that thread spawns a fresh worker
    for each finished run and hands it the run already queued: one pass could miss it.
    Python 3.11 has no public ``terminate_workers``, hence the private attributes."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            if process.is_alive():
                process.terminate()
        manager = getattr(pool, "_executor_manager_thread", None)
        if manager is None or not manager.is_alive():
            return
        time.sleep(0.05)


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
