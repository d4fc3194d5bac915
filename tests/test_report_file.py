"""Report sections: each command refreshes its own block and never truncates the file."""

from __future__ import annotations

from pathlib import Path

from benchmark.reporting.report_file import update_section


def test_sections_are_replaced_in_place_and_others_kept(tmp_path: Path) -> None:
    report = tmp_path / "perf.md"
    update_section(report, "perf env", "## Env\n\nold env", title="Performance")
    update_section(report, "perf algos", "## Algos\n\nalgos figures", title="Performance")
    update_section(report, "perf env", "## Env\n\nnew env", title="Performance")
    text = report.read_text()
    assert text.startswith("# Performance\n")
    assert "old env" not in text
    assert text.count("new env") == 1 and text.count("algos figures") == 1
    assert text.index("new env") < text.index("algos figures")  # order of first writing kept


def test_text_outside_the_sections_survives(tmp_path: Path) -> None:
    report = tmp_path / "perf.md"
    report.write_text("# Performance\n\nHand-written preface.\n")
    update_section(report, "perf env", "figures", title="ignored")
    update_section(report, "perf env", "figures 2", title="ignored")
    text = report.read_text()
    assert "Hand-written preface." in text and "figures 2" in text and "ignored" not in text
