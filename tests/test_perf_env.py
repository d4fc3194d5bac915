"""`bench perf env` runs end to end on tiny sizes and writes its tables (no timing asserts)."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from benchmark.cli import main
from benchmark.commands import perf_env as perf_env_command
from benchmark.perf import env as perf_env


def test_bench_perf_env_writes_both_settings_beside_the_reference(tmp_path: Path) -> None:
    report = tmp_path / "perf_env.md"
    code = main(["perf", "env", "--seconds", "0.02", "--decisions", "4", "--rounds", "2",
                 "--markdown", str(report)])
    assert code == 0
    text = report.read_text()
    for row in ("(a) gymnasium.make, 1 env | numba", "(a) gymnasium.make, 1 env | python",
                "(b) vector env, 2 rounds | numba", "(b) vector env, 2 rounds | python",
                "| core.step |", "| gymnasium.make env.step |", "Command: `bench perf env"):
        assert row in text, row


def test_budget_stops_on_decisions_or_time() -> None:
    budget = perf_env.Budget(seconds=10.0, decisions=5)
    assert not budget.spent(0.1, 4)
    assert budget.spent(0.1, 5)
    assert perf_env.Budget(seconds=0.5, decisions=None).spent(0.5, 1)


def test_bad_sizes_are_refused(capsys: pytest.CaptureFixture[str]) -> None:
    parser = argparse.ArgumentParser()
    perf_env_command.add_arguments(parser)
    assert perf_env_command.run(parser.parse_args(["--rounds", "0"])) == 2
    assert "--rounds" in capsys.readouterr().err
