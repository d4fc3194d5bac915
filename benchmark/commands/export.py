"""``bench export``: the small files of finished runs, copied where they can be committed."""

from __future__ import annotations

import argparse
from pathlib import Path

from benchmark.experiments.export import export_runs


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("out", type=Path,
                        help="where the results go (a runs root of their own, e.g. "
                             "reports/paper_runs)")
    parser.add_argument("--runs", type=Path, default=Path("runs"),
                        help="runs root to export from (default runs/)")
    parser.add_argument("--experiments", nargs="+", default=None, metavar="DIR",
                        help="only these experiment directories (fig11, ablations.paper, ...)")
    parser.add_argument("--models", action="store_true",
                        help="also copy the best (most wins against the expert) and the "
                             "last checkpoint of each run")


def run(args: argparse.Namespace) -> int:
    exported = export_runs(args.runs, args.out, args.experiments, args.models)
    size = sum(f.stat().st_size for f in args.out.rglob("*") if f.is_file()) if exported else 0
    print(f"exported {len(exported)} finished run(s) from {args.runs} to {args.out} "
          f"({size / 1e6:.1f} MB there); build a report from both with "
          f"`bench report --runs {args.runs} {args.out}`")
    return 0
