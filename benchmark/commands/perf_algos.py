"""``bench perf algos``: the matrix-game solver, LSTM gradient steps and replay memory."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch
from rich.console import Console
from rich.table import Table

from benchmark.perf.algos import (
    COLUMNS,
    Row,
    as_row,
    markdown,
    measure_solver,
    recurrent_module,
    report_header,
    row_cells,
)
from benchmark.reporting.report_file import update_section


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--batch", type=int, default=2048, help="games per solver call")
    parser.add_argument("--rows", type=int, default=7, help="own actions |U| (default: 7)")
    parser.add_argument("--cols", type=int, default=7, help="opponent actions |V| (default: 7)")
    parser.add_argument("--repeats", type=int, default=20, help="timed solver calls (median)")
    parser.add_argument(
        "--highs-games",
        type=int,
        default=None,
        help="games in the HiGHS loop (default: all of --batch; fewer are extrapolated)",
    )
    parser.add_argument(
        "--dtype", choices=("float32", "float64"), default="float32", help="solver input dtype"
    )
    parser.add_argument("--device", default="cpu", help="torch device: cpu, cuda or auto")
    parser.add_argument("--threads", type=int, default=1, help="torch CPU threads (default: 1)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random games")
    parser.add_argument(
        "--skip-recurrent", action="store_true", help="only the solver (no LSTM benchmarks)"
    )
    parser.add_argument("--markdown", type=Path, default=None, help="also write the report here")
    recurrent = recurrent_module()
    if recurrent is not None and hasattr(recurrent, "add_arguments"):
        try:
            recurrent.add_arguments(parser)
        except argparse.ArgumentError as error:  # an option both modules define: keep ours
            print(f"bench perf algos: recurrent option ignored ({error})", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    problems = _check_arguments(args)
    if problems:
        for problem in problems:
            print(f"bench perf algos: {problem}", file=sys.stderr)
        return 2

    torch.set_num_threads(args.threads)
    rows = measure_solver(args)
    recurrent = None if args.skip_recurrent else recurrent_module()
    if recurrent is not None:
        rows.extend(as_row(row) for row in recurrent.measure(args))
    elif not args.skip_recurrent:
        print("bench perf algos: benchmark.perf.recurrent not importable, LSTM rows skipped")
    header = report_header(args)
    _print_rich(header, rows)
    if args.markdown is not None:
        update_section(args.markdown, "bench perf algos", markdown(header, rows),
                       title="Performance")
        print(f"written {args.markdown}")
    return 0


def _check_arguments(args: argparse.Namespace) -> list[str]:
    problems = []
    for name in ("batch", "rows", "cols", "repeats", "threads"):
        if getattr(args, name) < 1:
            problems.append(f"--{name} must be >= 1, got {getattr(args, name)}")
    if args.highs_games is not None and args.highs_games < 1:
        problems.append(f"--highs-games must be >= 1, got {args.highs_games}")
    if args.device not in ("cpu", "cuda", "auto") and not args.device.startswith("cuda:"):
        problems.append(f"--device must be cpu, cuda, cuda:N or auto, got {args.device!r}")
    return problems


def _print_rich(header: list[str], rows: list[Row]) -> None:
    table = Table(title="bench perf algos")
    for name in COLUMNS:
        table.add_column(name)
    for row in rows:
        table.add_row(*row_cells(row))
    console = Console()
    for line in header:
        console.print(line)
    console.print(table)
