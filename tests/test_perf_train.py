"""`bench perf train` runs end to end on a tiny budget (no timing asserts): both settings
per algorithm, the evaluation timed both ways on equal records, the paper projected."""

from __future__ import annotations

from pathlib import Path

import pytest

from benchmark.cli import main
from benchmark.perf.training import measure, projections


def test_both_settings_are_measured_and_projected() -> None:
    measured = measure(["dqn"], 1200, 1200, 4, "combined_postures_easy_first", 2, 0)
    assert list(measured["setting"]) == ["1 env (Table 3)", "4 envs"]
    assert (measured[["train_ms_per_decision", "eval_s_autoreset", "eval_s_once"]] > 0).all().all()
    assert (measured["gradient_ms_per_decision"] < measured["train_ms_per_decision"]).all()
    projected = projections(measured)
    assert list(projected["runs"]) == [15, 15]  # 5 seeds x (fig10's 2 + fig11's 1 scenario)
    per_decision = projected["train_core_h"] * 3600 / (15 * 300_000)
    assert per_decision.to_numpy() == pytest.approx(measured["train_ms_per_decision"] / 1e3)


def test_bench_perf_train_writes_its_section(tmp_path: Path) -> None:
    report = tmp_path / "perf.md"
    assert main(["perf", "train", "--algorithms", "dqn", "--decisions", "1200", "--n-envs",
                 "2", "--rounds", "2", "--markdown", str(report)]) == 0
    text = report.read_text()
    for needle in ("<!-- begin bench perf train -->", "| dqn | 1 env (Table 3) | 1200 |",
                   "| dqn | 2 envs | 1200 |", "Same-run ratios", "evaluation (each model)",
                   "core-hours with the old"):
        assert needle in text, needle
    assert main(["perf", "train", "--decisions", "0"]) == 2
    assert main(["perf", "train", "--algorithms", "dqn", "--decisions", "1201",
                 "--n-envs", "2"]) == 2
