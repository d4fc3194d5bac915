"""``bench report``: figures, tables and REPORT.md rebuilt from stored runs."""

from __future__ import annotations

import argparse
from pathlib import Path

from benchmark.reporting.report import build_ablations, build_paper_profile, build_report


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--runs", type=Path, nargs="+", default=[Path("runs")],
                        help="runs roots written by bench train / evaluate or bench export, "
                             "read together (default runs/); a run in several is read "
                             "from the first where it is finished")
    parser.add_argument("--out", type=Path, default=Path("reports"),
                        help="folder for figures/, tables/ and REPORT.md (default reports/)")
    parser.add_argument("--only", choices=("ablations", "paper"), default=None,
                        help="ablations: write only ablations.md, its table and the kept "
                             "agents of its runs, and an existing REPORT.md's section on "
                             "the rounds' findings (the rest of it as it is); paper: rewrite "
                             "only REPORT.md's section on the paper profile's committed runs")
    parser.add_argument("--reading", default=None, metavar="NAME",
                        help="the reading of paper_configs/readings.yaml whose runs the "
                             "figures and tables show; default: fig10.yaml's own when its "
                             "runs are stored, else the one stored")
    parser.add_argument("--paper-runs", type=Path, default=None, metavar="DIR",
                        help="the paper profile's committed runs that REPORT.md counts "
                             "(default OUT/paper_runs)")


def run(args: argparse.Namespace) -> int:
    if args.only == "ablations":
        path = build_ablations(args.runs, args.out)
        if path is None:
            print("bench report: no runs of ablations.yaml's variants under "
                  f"{' '.join(map(str, args.runs))}")
            return 1
        print(f"wrote {path}")
        return 0
    if args.only == "paper":
        path = build_paper_profile(args.out, args.paper_runs)
        print(f"wrote {path}")
        return 0
    path = build_report(args.runs, args.out, paper_runs=args.paper_runs, reading=args.reading)
    print(f"wrote {path}")
    return 0
