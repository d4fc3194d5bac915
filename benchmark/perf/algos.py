"""Algorithm costs (``bench perf algos``): the batched matrix-game solver against HiGHS,
then LSTM figures.

The minimax head solves one ``|U| x |V|`` game per sampled next state on every gradient
step, so the solver is timed on ``--batch`` random 7 x 7 games (a minibatch of the paper's
game) and compared with what a per-sample LP would cost: scipy's HiGHS
(``linprog(method="highs")``) called once per game on the same games. The maximum error
of the solver's values against HiGHS, relative to each game's payoff range, is reported
beside the times. Smaller batches (acting: 1 game; a default SB3 minibatch: 32) show the
fixed per-call cost.

Then, if ``benchmark.perf.recurrent`` is importable, its ``measure(args)`` rows (LSTM
gradient steps per second against a bare ``torch.nn.LSTM``, replay-buffer memory) are
appended; they are mappings with the fields of :class:`Row`.
"""

from __future__ import annotations

import argparse
import importlib
import os
import platform
import statistics
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import torch
from scipy.optimize import linprog

from algos.minimax import solve_matrix_games
from benchmark.experiments.machine import cpu_model

COLUMNS = ("benchmark", "value", "baseline", "ratio", "goal", "note")


@dataclass(frozen=True)
class Row:
    """One benchmark result; the same keys as ``benchmark.perf.recurrent``'s row dicts.

    ``ratio`` is ``value / baseline`` in the direction ``goal`` states.
    """

    name: str
    value: float
    unit: str
    baseline: float | None = None
    ratio: float | None = None
    goal: str = ""
    note: str = ""


def measure_solver(args: argparse.Namespace) -> list[Row]:
    """Solver timings (median of ``--repeats`` calls) and the HiGHS comparison."""


    device = _device(args.device)
    dtype = getattr(torch, args.dtype)
    games = np.random.default_rng(args.seed).normal(size=(args.batch, args.rows, args.cols))
    q = torch.as_tensor(games, dtype=dtype, device=device)
    shape = f"{args.rows}x{args.cols}"

    solver_s = _median_seconds(lambda: solve_matrix_games(q), args.repeats, device)
    values = solve_matrix_games(q)[0].double().cpu().numpy()
    n_highs = args.batch if args.highs_games is None else min(args.highs_games, args.batch)
    highs_values, highs_s = _highs_loop(games[:n_highs])
    highs_batch_s = highs_s / n_highs * args.batch
    spread = games.max(axis=(1, 2)) - games.min(axis=(1, 2))
    error = np.abs(values[:n_highs] - highs_values) / spread[:n_highs]
    extrapolated = "" if n_highs == args.batch else f", extrapolated from {n_highs} games"

    rows = [
        Row(
            f"solve_matrix_games B={args.batch} {shape} ({args.dtype}, {device.type})",
            solver_s * 1e3,
            "ms",
            baseline=highs_batch_s * 1e3,
            ratio=highs_batch_s / solver_s,
            goal="ratio >= 500 (HiGHS loop time / solver time), value <= 20 ms on CPU",
            note=f"baseline = linprog(method='highs') per game{extrapolated}",
        ),
        Row(
            f"solver max error vs HiGHS, fraction of payoff range ({n_highs} games)",
            float(error.max()),
            "",
            goal="<= 1e-3",
            note=f"max absolute error {np.abs(values[:n_highs] - highs_values).max():.1e}",
        ),
    ]
    for small, use in ((1, "acting: one state"), (32, "SB3's default minibatch")):
        if small < args.batch:
            q_small = q[:small].clone()
            seconds = _median_seconds(
                lambda q_small=q_small: solve_matrix_games(q_small), 50, device
            )
            per_game_highs = highs_s / n_highs
            rows.append(
                Row(
                    f"solve_matrix_games B={small} {shape} ({args.dtype}, {device.type})",
                    seconds * 1e3,
                    "ms",
                    baseline=per_game_highs * small * 1e3,
                    ratio=per_game_highs * small / seconds,
                    goal="fixed per-call cost",
                    note=use,
                )
            )
    return rows


def _device(name: str) -> Any:
    if name == "auto":
        name = "cuda" if torch.cuda.is_available() else "cpu"
    return torch.device(name)


def _median_seconds(call: Any, repeats: int, device: Any) -> float:
    def sync() -> None:
        if device.type == "cuda":
            torch.cuda.synchronize(device)

    call()  # warm-up (allocations, CUDA kernels)
    sync()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        sync()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _highs_loop(games: np.ndarray) -> tuple[np.ndarray, float]:
    """One ``linprog(method="highs")`` per game (max v s.t. A^T x >= v, sum x = 1, x >= 0)."""

    _, m, n = games.shape
    cost = np.r_[np.zeros(m), -1.0]
    a_eq = np.r_[np.ones(m), 0.0][None]
    bounds = [(0.0, None)] * m + [(None, None)]
    values = np.empty(len(games))
    start = time.perf_counter()
    for index, game in enumerate(games):
        a_ub = np.hstack([-game.T, np.ones((n, 1))])
        result = linprog(
            cost, A_ub=a_ub, b_ub=np.zeros(n), A_eq=a_eq, b_eq=[1.0], bounds=bounds, method="highs"
        )
        values[index] = -result.fun
    return values, time.perf_counter() - start


def recurrent_module() -> Any:
    try:
        return importlib.import_module("benchmark.perf.recurrent")
    except ImportError:
        return None


def as_row(row: Any) -> Row:
    """A row from ``benchmark.perf.recurrent``: a mapping with :class:`Row`'s keys, or a Row."""
    if isinstance(row, Row):
        return row
    if isinstance(row, Mapping):
        known = {f.name for f in fields(Row)}
        return Row(**{key: value for key, value in row.items() if key in known})
    raise TypeError(f"bench perf algos: unexpected benchmark row {row!r}")


def row_cells(row: Row) -> list[str]:
    unit = f" {row.unit}" if row.unit else ""
    return [
        row.name,
        f"{_number(row.value)}{unit}",
        "" if row.baseline is None else f"{_number(row.baseline)}{unit}",
        "" if row.ratio is None else _number(row.ratio),
        row.goal,
        row.note,
    ]


def _number(value: float) -> str:
    magnitude = abs(value)
    if magnitude == 0 or 1e-2 <= magnitude < 1e5:
        return f"{value:.3g}" if magnitude < 100 else f"{value:.0f}"
    return f"{value:.1e}"


def report_header(args: argparse.Namespace) -> list[str]:
    return [
        f"command: bench perf algos {' '.join(sys.argv[3:]) if len(sys.argv) > 3 else ''}".strip(),
        f"machine: {cpu_model()}, {os.cpu_count()} logical CPUs, "
        f"{platform.system()} {platform.release()}",
        f"python {platform.python_version()}, torch {torch.__version__}, "
        f"torch threads {torch.get_num_threads()}, cuda available {torch.cuda.is_available()}",
        "load average at the end (1, 5, 15 min): "
        + ", ".join(f"{load:.2f}" for load in os.getloadavg()),
        f"solver games: B={args.batch}, {args.rows}x{args.cols}, N(0, 1) payoffs, seed {args.seed}",
    ]


def markdown(header: list[str], rows: list[Row]) -> str:
    lines = [
        "## Solver, LSTM and replay buffer (`bench perf algos`)",
        "",
        "Solver: `algos.minimax.solve_matrix_games` on one batch of random games, median of",
        "`--repeats` calls, against scipy's HiGHS called once per game on the same games.",
        "LSTM rows: `benchmark.perf.recurrent.measure`.",
        "",
    ]
    lines += [f"- {line}" for line in header]
    lines += ["", "| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for row in rows:
        cells = (cell.replace("|", "\\|") for cell in row_cells(row))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
