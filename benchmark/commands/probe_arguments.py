"""What the ``bench probe`` commands share: their arguments and how a report is written."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

from envs.files import write_atomic

# (runs root, groups, command line, rounds, seed, opponent) -> the report's Markdown
ReportBuilder = Callable[[str, list[str], str, int, int, str], str]
PROBE_OPPONENT = "expert"


def add_probe_arguments(parser: argparse.ArgumentParser, probed: str, rounds: int) -> None:
    """``--runs``, ``--groups``, ``--markdown``, ``--rounds``, ``--seed``; ``probed`` says
    which runs of the groups are probed."""
    parser.add_argument("--runs", default="runs", metavar="DIR",
                        help="runs root (default runs)")
    parser.add_argument("--groups", nargs="+", required=True, metavar="GROUP",
                        help="run groups: directories under --runs (ablations.combined, ...); "
                             f"their runs {probed} are probed")
    parser.add_argument("--markdown", required=True, metavar="PATH",
                        help="write the table (Markdown, 95 %% intervals over seeds) here")
    parser.add_argument("--rounds", type=int, default=rounds,
                        help=f"rounds played per run (default {rounds})")
    parser.add_argument("--seed", type=int, default=0,
                        help="first round's seed, and any draw of the probe (default 0)")
    parser.add_argument("--opponent", default=PROBE_OPPONENT, metavar="NAME",
                        help=f"the opponent the rounds are played against (default "
                             f"{PROBE_OPPONENT}; any expert, level or trivial opponent)")


def write_probe_report(args: argparse.Namespace, name: str, build: ReportBuilder) -> int:
    """Check the arguments, build the report with ``build`` and write it atomically; an
    exit status (2 with the reason on stderr for bad input or no run to probe)."""
    from envs.experts.opponent import EXPERT_NAMES

    if args.rounds < 1 or args.seed < 0:
        print(f"bench probe {name}: --rounds must be >= 1 and --seed >= 0, got {args.rounds} "
              f"and {args.seed}", file=sys.stderr)
        return 2
    if args.opponent not in EXPERT_NAMES:
        print(f"bench probe {name}: --opponent {args.opponent!r}; allowed: "
              f"{', '.join(EXPERT_NAMES)}", file=sys.stderr)
        return 2
    import torch

    torch.set_num_threads(1)  # one observation at a time; beside training, threads contend
    command = (f"bench probe {name} --runs {args.runs} --groups {' '.join(args.groups)} "
               f"--markdown {args.markdown} --rounds {args.rounds} --seed {args.seed}"
               + (f" --opponent {args.opponent}" if args.opponent != PROBE_OPPONENT else ""))
    try:
        text = build(args.runs, args.groups, command, args.rounds, args.seed, args.opponent)
    except (FileNotFoundError, ValueError) as error:
        print(f"bench probe {name}: {error}", file=sys.stderr)
        return 2
    write_atomic(args.markdown, text)
    print(f"wrote {args.markdown}")
    return 0
