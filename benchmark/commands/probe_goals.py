"""``bench probe goals``: how much a goal-conditioned agent's values and actions follow its goal."""

from __future__ import annotations

import argparse

from benchmark.commands.probe_arguments import add_probe_arguments, write_probe_report
from benchmark.matches.goal_probe import PROBE_ROUNDS, build_goal_probe_report


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_probe_arguments(parser, "on the goal env", PROBE_ROUNDS)


def run(args: argparse.Namespace) -> int:
    return write_probe_report(args, "goals", build_goal_probe_report)
