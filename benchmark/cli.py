"""Entry point of the `bench` command.

Each subcommand lives in its own module of :mod:`benchmark.commands`, exposing
``add_arguments(parser)`` and ``run(args) -> int``; this file only wires them together.
Only the module of the subcommand being run is imported, so that ``bench --help`` imports
none of torch, SB3 or numba.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

# Before torch is imported (c10 reads it once): large tensors on transparent huge pages. On
# this project's 2-core machine a fresh 50 MB activation otherwise costs its page faults at
# every gradient step; with it an LSTM-DQN step (batch 512 x 100) took 16 % less
# (reports/perf.md). Worker processes inherit it; THP_MEM_ALLOC_ENABLE=0 turns it off.
os.environ.setdefault("THP_MEM_ALLOC_ENABLE", "1")

PACKAGE = "benchmark.commands"
# subcommand path -> (module, one-line help)
COMMANDS: dict[tuple[str, ...], tuple[str, str]] = {
    ("play",): (f"{PACKAGE}.play", "play rounds between two policies and print the score"),
    ("train",): (f"{PACKAGE}.train", "train one run of one algorithm from one posture"),
    ("evaluate",): (f"{PACKAGE}.evaluate", "play each checkpoint of a run against the experts"),
    ("reproduce",): (f"{PACKAGE}.reproduce", "re-run the paper's experiments and write the report"),
    ("report",): (f"{PACKAGE}.report", "rebuild figures, tables and REPORT.md from stored runs"),
    ("export",): (f"{PACKAGE}.export", "copy the small files of finished runs to commit them"),
    ("check",): (f"{PACKAGE}.check", "compare a fixed-seed run's metrics with the reference"),
    ("tune",): (f"{PACKAGE}.tune", "optuna study over an algorithm's search space"),
    ("probe", "goals"): (f"{PACKAGE}.probe_goals",
                         "how much a goal-conditioned agent's values and actions follow its goal"),
    ("probe", "head"): (f"{PACKAGE}.probe_head",
                        "how a minimax-head agent values the opponent it actually meets"),
    ("perf", "env"): (f"{PACKAGE}.perf_env", "environment throughput against the reference"),
    ("perf", "algos"): (f"{PACKAGE}.perf_algos", "solver, LSTM and replay-buffer benchmarks"),
    ("perf", "train"): (f"{PACKAGE}.perf_train",
                        "training and evaluation cost, one env against several"),
    ("perf", "reproduce"): (f"{PACKAGE}.perf_reproduce",
                            "where a bench reproduce profile's wall time goes"),
}


Leaves = dict[tuple[str, ...], argparse.ArgumentParser]


def build_parser() -> tuple[argparse.ArgumentParser, Leaves]:
    """The top-level parser and the (still empty) parser of every subcommand."""
    parser = argparse.ArgumentParser(
        prog="bench", description="Play, measure and reproduce the paper's experiments."
    )
    subparsers = parser.add_subparsers(dest="command", required=True)
    groups: dict[str, argparse._SubParsersAction] = {}
    leaves: Leaves = {}
    for path, (module_name, help_text) in COMMANDS.items():
        if len(path) == 1:
            sub = subparsers.add_parser(path[0], help=help_text, description=help_text)
        else:
            if path[0] not in groups:
                group = subparsers.add_parser(path[0], help=f"{path[0]} subcommands")
                groups[path[0]] = group.add_subparsers(dest="subcommand", required=True)
            sub = groups[path[0]].add_parser(path[1], help=help_text, description=help_text)
        sub.set_defaults(_module=module_name)
        leaves[path] = sub
    return parser, leaves


def selected_command(argv: Sequence[str]) -> tuple[str, ...] | None:
    """The subcommand path named by the leading words of ``argv``, if any."""
    for path in COMMANDS:
        if tuple(argv[: len(path)]) == path:
            return path
    return None


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser, leaves = build_parser()
    path = selected_command(argv)
    if path is not None:
        # Declare the subcommand's own options before parsing, so --help lists them too.
        importlib.import_module(COMMANDS[path][0]).add_arguments(leaves[path])
    args = parser.parse_args(argv)
    module = importlib.import_module(args._module)
    return int(module.run(args) or 0)


if __name__ == "__main__":
    raise SystemExit(main())
