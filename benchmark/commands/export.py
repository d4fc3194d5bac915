"""``bench export``: the small files of finished runs, copied where they can be committed."""

from __future__ import annotations

import argparse
from pathlib import Path

from benchmark.experiments.configs import load_readings
from benchmark.experiments.export import export_checkpoints, export_runs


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
    parser.add_argument("--fig12-models", action="store_true",
                        help="also copy the checkpoints Fig. 12 flies under each reading (the "
                             "best LSTM-DQN-HER checkpoint of fig10 per posture), so that "
                             "`bench report` can draw Fig. 12 from the export alone")


def run(args: argparse.Namespace) -> int:
    exported = export_runs(args.runs, args.out, args.experiments, args.models)
    if args.fig12_models:
        from benchmark.reporting.trajectories import fig12_choices  # imports matplotlib

        chosen = [choice["checkpoint"] for reading in load_readings()
                  for choice in fig12_choices(args.runs, reading)]
        for copy in export_checkpoints(args.runs, args.out, chosen):
            print(f"Fig. 12's model: {copy}")
    size = sum(f.stat().st_size for f in args.out.rglob("*") if f.is_file()) if exported else 0
    print(f"exported {len(exported)} finished run(s) from {args.runs} to {args.out} "
          f"({size / 1e6:.1f} MB there); build a report from both with "
          f"`bench report --runs {args.runs} {args.out}`")
    return 0
