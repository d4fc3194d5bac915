"""``bench evaluate``: play a run's checkpoints (or one of them) against the experts."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.progress import Progress as Bar
from rich.table import Table

from benchmark.experiments.evaluation import (
    evaluate_checkpoint,
    evaluate_run,
    evaluation_settings,
    other_game,
)
from benchmark.experiments.runs import (
    RunPaths,
    checkpoint_timesteps,
    run_of_checkpoint,
    write_json_atomic,
)
from envs.experts import EXPERT_NAMES
from envs.files import write_atomic


# ---------------------------------------------------------------------------- output
def render_results(records: Sequence[dict[str, Any]], title: str) -> None:
    """Print one row per checkpoint and opponent as a rich table."""

    table = Table(title=title)
    for column in ("checkpoint", "opponent", "W-L-D", "hits red/blue", "mean kill time"):
        table.add_column(column, justify="left" if column in ("checkpoint", "opponent")
                         else "right")
    for record in records:
        for opponent, result in record["opponents"].items():
            kills = result["kill_times_s"]
            table.add_row(
                record["checkpoint"], opponent,
                f"{result['wins']}-{result['losses']}-{result['draws']}",
                f"{result['hits_red']}/{result['hits_blue']}",
                f"{np.mean(kills):.1f} s" if kills else "-",
            )
    Console().print(table)


# ---------------------------------------------------------------------------- CLI
def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.description = (
        "Deterministic rounds (epsilon = 0) of trained checkpoints against the experts. A run "
        "directory evaluates all its checkpoints, skipping those with an eval/step_K.json "
        "(resumable); a checkpoint .zip inside a run directory is evaluated afresh and its "
        "eval/step_K.json written (overwritten) too. Round i is seeded seed + i."
    )
    parser.add_argument("target", metavar="RUN_OR_CHECKPOINT",
                        help="a run directory (with config.json) or one of its "
                             "checkpoints/step_K.zip")
    parser.add_argument("--opponents", nargs="+", default=None, metavar="NAME",
                        help=f"'all' or expert names ({', '.join(EXPERT_NAMES)}); default: "
                             "the run's evaluation opponents")
    parser.add_argument("--rounds", type=int, default=None,
                        help="rounds per opponent (default: the run's, usually 100)")
    parser.add_argument("--seed", type=int, default=None,
                        help="round i is seeded seed + i (default: the run's evaluation seed)")
    parser.add_argument("--json", default=None,
                        help="also write the results as JSON to this path ('-' for stdout)")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE",
                        help="play under another game rule (scenario.weapon_zone.active="
                             "literal, aircraft.nz_max=7, ...); repeatable. The results are "
                             "printed (and written with --json), never stored in the run's "
                             "eval/, which holds its own game's")


def _error(message: str) -> int:
    print(f"bench evaluate: {message}", file=sys.stderr)
    return 2


def _target(path: Path) -> tuple[RunPaths, Path | None] | str:
    """The run and (for a .zip) the checkpoint named on the command line, or an error."""
    if path.is_dir():
        run = RunPaths(path)
        if not run.config.is_file():
            return f"{path}: not a run directory (no config.json)"
        return run, None
    if path.is_file():
        if path.suffix != ".zip":
            return f"{path}: expected a run directory or a checkpoint .zip"
        try:
            checkpoint_timesteps(path)
        except ValueError as error:
            return str(error)
        run = run_of_checkpoint(path)
        if not run.config.is_file():
            return f"{path}: not inside a run directory (no {run.config})"
        return run, path
    return f"no such run directory or checkpoint: {path}"


def run(args: argparse.Namespace) -> int:
    found = _target(Path(args.target))
    if isinstance(found, str):
        return _error(found)
    paths, checkpoint = found
    if args.rounds is not None and args.rounds < 1:
        return _error(f"--rounds must be >= 1, got {args.rounds}")
    if args.seed is not None and args.seed < 0:
        return _error(f"--seed must be >= 0, got {args.seed}")
    try:
        config = paths.load_config()
        opponents, rounds, seed = evaluation_settings(config, args.opponents, args.rounds,
                                                      args.seed)
    except ValueError as error:
        return _error(f"--opponents: {error}" if "opponent" in str(error) else str(error))
    try:
        game = other_game(config, args.overrides)
    except ValueError as error:
        return _error(str(error))
    if not paths.checkpoints() and checkpoint is None:
        return _error(f"{paths.root}: no checkpoints/step_K.zip to evaluate")
    if game is not None:  # another game's results never go into the run's eval/
        chosen = [checkpoint] if checkpoint is not None else [p for _, p in paths.checkpoints()]
        records = [evaluate_checkpoint(paths, path, opponents, rounds, seed, game=game)
                   for path in chosen]
    elif checkpoint is not None:
        record = evaluate_checkpoint(paths, checkpoint, opponents, rounds, seed)
        write_json_atomic(paths.evaluation(record["timesteps"]), record)
        records = [record]
    else:
        records = _evaluate_with_progress(paths, opponents, rounds, seed)
    played_in = records[0].get("scenario", config.scenario) if records else ""
    title = (f"{config.algo} {config.scenario} seed {config.seed}"
             f"{f' in {played_in}' if game is not None else ''}: "
             f"{rounds} rounds per opponent, seed {seed}"
             f"{', target network' if config.evaluation.acting_network == 'target' else ''}")
    if args.json == "-":
        print(json.dumps(records, indent=2))
    else:
        render_results(records, title)
        if args.json:

            write_atomic(args.json, json.dumps(records, indent=2) + "\n")
    return 0


def _evaluate_with_progress(
    paths: RunPaths, opponents: list[str], rounds: int, seed: int
) -> list[dict[str, Any]]:
    """:func:`evaluate_run` with a rich progress bar on stderr."""

    with Bar(console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task("checkpoints", total=None)

        def update(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)

        return evaluate_run(paths, opponents, rounds, seed, progress=update)
