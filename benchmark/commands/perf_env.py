"""``bench perf env``: environment throughput against the plain-Python reference."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import gymnasium as gym

import envs  # noqa: F401  (registers the ids)
from benchmark.perf.env import (
    REPORT_PREFACE,
    Budget,
    Measurement,
    format_report,
    single_env_breakdown,
    time_single,
    time_vector,
)
from benchmark.reporting.report_file import update_section


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", default="fig9c", help="scenario name or YAML path")
    parser.add_argument("--opponent", default="expert", help="blue's expert (default: expert)")
    parser.add_argument("--rounds", type=int, default=256, help="rounds of the vector env")
    parser.add_argument("--seconds", type=float, default=3.0,
                        help="time budget of each measurement (default: 3)")
    parser.add_argument("--decisions", type=int, default=None,
                        help="stop each measurement after this many decisions (all rounds)")
    parser.add_argument("--seed", type=int, default=0, help="seed of rounds and red's actions")
    parser.add_argument("--markdown", type=Path, default=None, help="write the tables here")


def run(args: argparse.Namespace) -> int:
    if args.rounds < 1 or args.seconds <= 0 or (args.decisions is not None and args.decisions < 1):
        print("bench perf env: --rounds and --decisions must be >= 1, --seconds > 0",
              file=sys.stderr)
        return 2


    budget = Budget(args.seconds, args.decisions)
    results: list[Measurement] = []
    for backend in ("numba", "python"):
        env = gym.make("TZSG3D-v0", scenario=args.scenario, opponent=args.opponent,
                       backend=backend)
        results.append(time_single(env, budget, args.seed, "(a) gymnasium.make, 1 env", backend))
        env.close()
    for backend in ("numba", "python"):
        vector = gym.make_vec("TZSG3D-v0", num_envs=args.rounds,
                              vectorization_mode="vector_entry_point", scenario=args.scenario,
                              opponent=args.opponent, backend=backend)
        results.append(time_vector(vector, budget, args.seed,
                                   f"(b) vector env, {args.rounds} rounds", backend))
        vector.close()
    breakdown = single_env_breakdown(args.scenario, args.opponent, budget, args.seed)
    report = format_report(results, breakdown, args)
    print(report)
    if args.markdown is not None:
        section = f"## Environment throughput (`bench perf env`)\n\n{REPORT_PREFACE}\n\n{report}"
        update_section(args.markdown, "bench perf env", section, title="Performance")
        print(f"written {args.markdown}")
    return 0
