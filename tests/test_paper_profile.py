"""REPORT.md counts the committed runs of the paper profile: how many of the planned runs
are finished under the committed root, what each scored, and nothing it did not finish."""

from __future__ import annotations

from pathlib import Path

from benchmark.cli import main
from benchmark.experiments.planning import PlannedRun, plan_runs
from benchmark.experiments.runs import write_json_atomic
from benchmark.reporting.paper_profile import final_scores, finished_runs, paper_profile_lines


def _store(run: PlannedRun, wins: list[int], finished: bool = True) -> None:
    """A run with one evaluation record per checkpoint (1000 decisions apart)."""
    paths = run.paths
    paths.root.mkdir(parents=True)
    write_json_atomic(paths.root / "config.json", run.config.as_json())
    for index, won in enumerate(wins, start=1):
        record = {"checkpoint": f"step_{1000 * index:07d}", "timesteps": 1000 * index,
                  "episodes": index, "rounds": 100, "seed": 0,
                  "opponents": {"expert": {"wins": won, "losses": 100 - won, "draws": 0}}}
        write_json_atomic(paths.eval_dir / f"step_{1000 * index:07d}.json", record)
    write_json_atomic(paths.train_done, {})
    if finished:
        write_json_atomic(paths.eval_done, {})


def test_the_section_counts_finished_runs_and_scores_their_final_window(tmp_path: Path) -> None:
    planned = plan_runs(["fig10"], "paper", None, tmp_path, reading="paper")
    ddqn = sorted((r for r in planned if r.config.algo == "ddqn" and r.config.scenario == "fig9a"),
                  key=lambda r: r.config.seed)
    # ten checkpoints: the final window is the last two
    _store(ddqn[0], [0] * 8 + [40, 60])
    _store(ddqn[1], [100] * 8 + [20, 40])
    _store(ddqn[2], [100] * 10, finished=False)  # trained, its evaluation cut short
    all_planned, finished = finished_runs(tmp_path, ["fig10"])
    assert len(all_planned) == 50
    assert [r.config.seed for r in finished] == [0, 1]

    scores = final_scores(tmp_path, finished)
    assert len(scores) == 1
    row = scores.iloc[0]
    assert (row["algo"], row["scenario"], row["opponent"], row["seeds"]) == (
        "ddqn", "fig9a", "expert", 2)
    assert row["decisions"] == 10_000 and row["checkpoints"] == 10
    assert row["final win %"].startswith("40 [")  # seeds 0.5 and 0.3
    assert row["best checkpoint win %"] == "100"

    text = "\n".join(paper_profile_lines(tmp_path, "reports/paper_runs", ["fig10"]))
    assert "**2 of the 50 runs** of fig10 at `--profile paper`" in text
    assert "fig10/ddqn/fig9a/seed_0, fig10/ddqn/fig9a/seed_1." in text
    assert "seed_2" not in text
    assert "Missing: 48 run(s)" in text


def test_no_committed_runs_says_so(tmp_path: Path) -> None:
    text = "\n".join(paper_profile_lines(tmp_path / "absent", "reports/paper_runs"))
    assert "**0 of the 75 runs** of fig10, fig11" in text


def test_bench_report_only_paper_rewrites_that_section_alone(tmp_path: Path) -> None:
    out = tmp_path / "reports"
    out.mkdir()
    report = out / "REPORT.md"
    report.write_text("# Reproduction\n\nThe quick profile's figures.\n")
    assert main(["report", "--out", str(out), "--only", "paper"]) == 0
    first = report.read_text()
    assert first.startswith("# Reproduction\n\nThe quick profile's figures.\n")
    assert "**0 of the 75 runs**" in first
    planned = plan_runs(["fig10", "fig11"], "paper", None, out / "paper_runs", reading="paper")
    _store(planned[0], [10, 20])
    assert main(["report", "--out", str(out), "--only", "paper"]) == 0
    second = report.read_text()
    assert "**1 of the 75 runs**" in second and "**0 of the 75 runs**" not in second
    assert second.count("<!-- begin paper profile -->") == 1
    assert "The quick profile's figures." in second
