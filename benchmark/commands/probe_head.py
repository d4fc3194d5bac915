"""``bench probe head``: how a minimax-head agent values the opponent it actually meets."""

from __future__ import annotations

import argparse

from benchmark.commands.probe_arguments import add_probe_arguments, write_probe_report
from benchmark.matches.head_probe import PROBE_ROUNDS, build_head_probe_report


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_probe_arguments(parser, "(with the minimax head, or without it as a baseline)",
                        PROBE_ROUNDS)


def run(args: argparse.Namespace) -> int:
    return write_probe_report(args, "head", build_head_probe_report)
