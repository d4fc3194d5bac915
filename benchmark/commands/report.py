"""``bench report``: figures, tables and REPORT.md rebuilt from stored runs."""

from __future__ import annotations

import argparse
from pathlib import Path

from benchmark.reporting.report import build_report


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--runs", type=Path, default=Path("runs"),
                        help="runs root written by bench train / evaluate (default runs/)")
    parser.add_argument("--out", type=Path, default=Path("reports"),
                        help="folder for figures/, tables/ and REPORT.md (default reports/)")


def run(args: argparse.Namespace) -> int:
    path = build_report(args.runs, args.out)
    print(f"wrote {path}")
    return 0
