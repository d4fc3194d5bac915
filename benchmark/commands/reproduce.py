"""``bench reproduce``: train and evaluate every run of the named experiments, then report."""

from __future__ import annotations

import argparse
import shlex
import signal
import sys
from datetime import UTC, datetime
from pathlib import Path

from rich.console import Console

from benchmark.commands.console import print_error
from benchmark.experiments.configs import (
    ALGORITHM_ORDER,
    ConfigError,
    list_experiments,
    load_profile,
    parse_overrides,
)
from benchmark.experiments.execution import ManifestRecorder, execute_planned
from benchmark.experiments.params_file import overrides_by_algorithm
from benchmark.experiments.planning import parse_shard, plan_runs, shard_of
from benchmark.experiments.ray_executor import ExecutorError, check_ray_arguments
from benchmark.reporting.report import build_report


def add_arguments(parser: argparse.ArgumentParser) -> None:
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
    parser.add_argument("--reading", default=None, metavar="NAME",
                        help="train under this reading of paper_configs/readings.yaml "
                             "(paper: the paper-literal one); default: each experiment's own "
                             "(fig10, fig11: default; ablations: paper)")
    parser.add_argument("--variants", nargs="+", default=None, metavar="NAME",
                        help="only these variants of experiments that list variants "
                             "(ablations.yaml); default: all")
    parser.add_argument("--algorithms", nargs="+", default=None, metavar="ALGO",
                        choices=ALGORITHM_ORDER,
                        help="only the runs of these algorithms; default: every one the "
                             "experiments list")
    parser.add_argument("--shard", default=None, metavar="K/N",
                        help="run only the K-th of N disjoint shards of the planned runs "
                             "(K from 1; the N shards together are every run once)")
    parser.add_argument("--no-report", action="store_true",
                        help="train and evaluate only; build the report later with bench report")


def run(args: argparse.Namespace) -> int:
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
                            overrides_by_algorithm(args.params), args.variants,
                            args.algorithms, args.reading)
        total = len(planned)
        if args.shard is not None:
            k, n = parse_shard(args.shard)
            planned = shard_of(planned, k, n)
            console.print(f"shard {k}/{n}: {len(planned)} of the {total} planned runs")
    except ConfigError as error:
        print_error(console, error)
        return 2
    started = datetime.now(UTC).isoformat(timespec="seconds")
    record = ManifestRecorder(args.runs, args, seeds, started)
    todo = [r for r in planned if not r.finished]
    console.print(f"{len(planned)} runs ({len(planned) - len(todo)} already finished), "
                  f"profile {args.profile}, seeds {seeds}, {args.jobs} job(s)")
    previous_handler = signal.signal(signal.SIGTERM, _interrupt)
    try:
        results, failed = execute_planned(todo, args.jobs, console, args.executor,
                                          args.address, on_progress=record)
    except ExecutorError as error:  # the cluster at --address cannot be reached
        print_error(console, error)
        return 2
    except KeyboardInterrupt:
        record(record.results, record.failed, status="interrupted")
        console.print(f"[red]interrupted[/red]: {len(record.results)} run(s) finished and kept "
                      f"in {args.runs}; the runs in flight start over next time")
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous_handler)
    record(results, failed, status="finished")
    if failed:
        console.print(f"[red]{len(failed)} run(s) failed:[/red] {', '.join(failed)}")
    if not args.no_report:

        report = build_report(args.runs, args.out, reading=args.reading)
        console.print(f"report: {report}")
    return 1 if failed else 0


def _interrupt(signum: int, frame: object) -> None:
    """SIGTERM ends ``bench reproduce`` as Ctrl-C does, through its bookkeeping."""
    raise KeyboardInterrupt(signal.Signals(signum).name)
