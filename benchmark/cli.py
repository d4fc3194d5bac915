"""Entry point of the `bench` command.

Each subcommand lives in its own module exposing ``add_arguments(parser)`` and
``run(args) -> int``; this file only wires them together, importing them lazily so
that ``bench --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

# subcommand path -> (module, one-line help)
COMMANDS: dict[tuple[str, ...], tuple[str, str]] = {
    ("play",): ("benchmark.play", "play rounds between two policies and print the score"),
    ("perf", "env"): ("benchmark.perf_env", "environment throughput against the reference"),
    ("perf", "algos"): ("benchmark.perf_algos", "solver, LSTM and replay-buffer benchmarks"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bench", description=__doc__.splitlines()[0])
    subparsers = parser.add_subparsers(dest="command", required=True)
    groups: dict[str, argparse._SubParsersAction] = {}
    for path, (module_name, help_text) in COMMANDS.items():
        if len(path) == 1:
            sub = subparsers.add_parser(path[0], help=help_text)
        else:
            if path[0] not in groups:
                group = subparsers.add_parser(path[0], help=f"{path[0]} subcommands")
                groups[path[0]] = group.add_subparsers(dest="subcommand", required=True)
            sub = groups[path[0]].add_parser(path[1], help=help_text)
        sub.set_defaults(_module=module_name)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    # Let each subcommand declare its own arguments before the full parse.
    known, _ = parser.parse_known_args(argv) if argv else (None, None)
    if known is None:
        parser.print_help()
        return 2
    module = importlib.import_module(known._module)
    sub_parser = _find_subparser(parser, argv)
    module.add_arguments(sub_parser)
    args = parser.parse_args(argv)
    return int(module.run(args) or 0)


def _find_subparser(parser: argparse.ArgumentParser, argv: list[str]) -> argparse.ArgumentParser:
    current = parser
    for token in argv:
        actions = [a for a in current._actions if isinstance(a, argparse._SubParsersAction)]
        if not actions or token not in actions[0].choices:
            break
        current = actions[0].choices[token]
    return current


if __name__ == "__main__":
    raise SystemExit(main())
