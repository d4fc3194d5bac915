"""``bench probe goals``: how much a goal-conditioned agent's values and actions follow its goal."""

from __future__ import annotations

import argparse
import sys

from benchmark.matches.goal_probe import PROBE_ROUNDS, build_goal_probe_report
from envs.files import write_atomic


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--runs", default="runs", metavar="DIR",
                        help="runs root (default runs)")
    parser.add_argument("--groups", nargs="+", required=True, metavar="GROUP",
                        help="run groups: directories under --runs (ablations.combined, ...); "
                             "their runs on the goal env are probed")
    parser.add_argument("--markdown", required=True, metavar="PATH",
                        help="write the table (Markdown, 95 %% intervals over seeds) here")
    parser.add_argument("--rounds", type=int, default=PROBE_ROUNDS,
                        help=f"rounds played with the real goal per run (default {PROBE_ROUNDS})")
    parser.add_argument("--seed", type=int, default=0,
                        help="first round's seed, and the goals' draw (default 0)")


def run(args: argparse.Namespace) -> int:
    if args.rounds < 1 or args.seed < 0:
        print(f"bench probe goals: --rounds must be >= 1 and --seed >= 0, got {args.rounds} "
              f"and {args.seed}", file=sys.stderr)
        return 2
    import torch

    torch.set_num_threads(1)  # one observation at a time; beside training, threads contend
    command = (f"bench probe goals --runs {args.runs} --groups {' '.join(args.groups)} "
               f"--markdown {args.markdown} --rounds {args.rounds} --seed {args.seed}")
    try:
        text = build_goal_probe_report(args.runs, args.groups, command, args.rounds, args.seed)
    except (FileNotFoundError, ValueError) as error:
        print(f"bench probe goals: {error}", file=sys.stderr)
        return 2
    write_atomic(args.markdown, text)
    print(f"wrote {args.markdown}")
    return 0
