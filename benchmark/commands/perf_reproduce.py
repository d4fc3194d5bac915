"""``bench perf reproduce``: where a reproduction's wall time goes, and the paper's projection."""

from __future__ import annotations

import argparse
from pathlib import Path

from benchmark.perf.reproduce import perf_text, write_perf_section


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--runs", type=Path, default=Path("runs"),
                        help="root of the runs of one profile (default runs/)")
    parser.add_argument("--groups", nargs="+", default=None, metavar="GROUP",
                        help="only these run groups (fig11, ablations.combined, ...): their "
                             "own section")
    parser.add_argument("--markdown", type=Path, default=None,
                        help="write the section into this report (e.g. reports/perf.md)")


def run(args: argparse.Namespace) -> int:
    text = perf_text(args.runs, args.groups)
    if text is None:
        groups = f" of {', '.join(args.groups)}" if args.groups else ""
        print(f"{args.runs}: no finished runs{groups} (train_done.json) to measure")
        return 2
    print(text)
    if args.markdown is not None:
        write_perf_section(args.runs, args.markdown, args.groups)
    return 0
