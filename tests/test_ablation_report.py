"""``reports/ablations.md``: every variant's runs side by side, with Student-t intervals
over seeds and each variant's change against the reading it modifies."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from benchmark.cli import main
from benchmark.experiments.runs import RunPaths
from benchmark.reporting import report as report_module
from benchmark.reporting.ablations import reference_of, t_interval, welch_interval


def _run(root: Path, variant: str, seed: int, wins: list[int]) -> None:
    """A finished ablation run whose checkpoints won ``wins`` of 100 against the expert."""
    paths = RunPaths.of(root, f"ablations.{variant}", "dqn", "fig9c", seed)
    paths.eval_dir.mkdir(parents=True)
    paths.config.write_text(json.dumps({"experiment": "ablations", "variant": variant,
                                        "algo": "dqn", "scenario": "fig9c", "seed": seed}))
    for k, won in enumerate(wins, start=1):
        score = {"wins": won, "losses": 100 - won, "draws": 0, "hits_red": 3 * won,
                 "hits_blue": 0, "kill_times_s": [10.0] * won, "mean_length": 50.0,
                 "crashes_red": 0}
        (paths.eval_dir / f"step_{1000 * k:07d}.json").write_text(json.dumps(
            {"timesteps": 1000 * k, "episodes": k, "rounds": 100,
             "opponents": {"expert": score, "straight": {**score, "wins": 0, "losses": 0,
                                                         "draws": 100, "kill_times_s": []}}}))
    for marker in (paths.train_done, paths.eval_done):
        marker.write_text("{}")


def test_intervals() -> None:
    mean, low, high = t_interval([0.1, 0.2, 0.3])
    assert mean == pytest.approx(0.2)
    assert (low, high) == pytest.approx((0.2 - 0.2484, 0.2 + 0.2484), abs=1e-3)  # t_2 = 4.303
    assert t_interval([0.4]) == (0.4, 0.4, 0.4)
    difference, low, high = welch_interval([0.5, 0.6, 0.7], [0.1, 0.2, 0.3])
    assert difference == pytest.approx(0.4) and 0.0 < low < 0.4 < high
    names = ["paper", "combined", "egocentric", "combined_without_egocentric"]
    assert [reference_of(n, names) for n in names] == [None, "paper", "paper", "combined"]


def test_bench_report_writes_the_ablations_alone(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str],
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    runs, out = tmp_path / "runs", tmp_path / "reports"
    for seed, (paper, combined) in enumerate(((0, 40), (2, 50), (1, 60))):
        _run(runs, "paper", seed, [0, paper])
        _run(runs, "combined", seed, [10, combined])
    kept: list[Path] = []
    monkeypatch.setattr(report_module, "keep_agents",
                        lambda results, where: kept.append(Path(where)))
    assert main(["report", "--runs", str(runs), "--out", str(out), "--only", "ablations"]) == 0
    text = (out / "ablations.md").read_text()
    assert not (out / "REPORT.md").exists()
    assert kept == [out / "agents"]  # the agents are kept with or without a REPORT.md
    rows = {line.split("|")[1].strip(): line for line in text.splitlines()
            if line.startswith("| paper") or line.startswith("| combined")}
    assert set(rows) == {"paper", "combined"}
    # final window = the last checkpoint of two; "all" averages expert and straight
    assert "| 50 [" in rows["combined"] and "| 25 [" in rows["combined"]
    assert "moves" in rows["combined"] and "| paper |" in rows["combined"]
    assert "Not run yet" in text and "egocentric" in text
    assert (out / "tables" / "ablations_per_run.csv").is_file()
    assert main(["report", "--runs", str(tmp_path / "none"), "--out", str(out),
                 "--only", "ablations"]) == 1


def test_a_variant_with_one_seed_gets_no_interval(tmp_path: Path) -> None:
    runs, out = tmp_path / "runs", tmp_path / "reports"
    for seed in range(3):
        _run(runs, "paper", seed, [0, 10 * seed])
    _run(runs, "egocentric", 0, [0, 90])
    assert main(["report", "--runs", str(runs), "--out", str(out), "--only", "ablations"]) == 0
    row = next(line for line in (out / "ablations.md").read_text().splitlines()
               if line.startswith("| egocentric"))
    assert "needs 2+ seeds each" in row and "moves" not in row


def test_a_variant_whose_reference_did_not_run_gets_no_difference(tmp_path: Path) -> None:
    """combined_without_egocentric modifies combined: with combined not run, its row names
    combined and gives no Δ, rather than a Δ against whichever variant ran first."""
    runs, out = tmp_path / "runs", tmp_path / "reports"
    for seed in range(3):
        _run(runs, "paper", seed, [0, 10 * seed])
        _run(runs, "combined_without_egocentric", seed, [0, 50 + seed])
    assert main(["report", "--runs", str(runs), "--out", str(out), "--only", "ablations"]) == 0
    row = next(line for line in (out / "ablations.md").read_text().splitlines()
               if line.startswith("| combined_without_egocentric"))
    assert "| combined | – (not run) |" in row and "moves" not in row


def test_a_longer_variant_is_compared_at_its_references_budget(tmp_path: Path) -> None:
    """combined_postures_easy_first_n8 names its references: the first with runs is used,
    and its own runs are scored on their checkpoints up to the reference's budget."""
    runs, out = tmp_path / "runs", tmp_path / "reports"
    for seed, late in enumerate((80, 90, 100)):
        _run(runs, "combined_postures_easy_first", seed, [10, 20, 20, 30, 30])  # 5,000
        _run(runs, "combined_postures_easy_first_n8", seed, [10, 20, 20, 30, 30] + [late] * 5)
    assert main(["report", "--runs", str(runs), "--out", str(out), "--only", "ablations"]) == 0
    row = next(line for line in (out / "ablations.md").read_text().splitlines()
               if line.startswith("| combined_postures_easy_first_n8"))
    # at 10,000 it wins 90 % against the expert, but at equal decisions the same as its
    # reference: the Δ is 0, not the late gain
    assert "| 90 [" in row
    assert "combined_postures_easy_first (both at 5,000)" in row and "| +0 [" in row
    assert "moves" not in row


def test_a_shorter_variant_is_compared_with_its_reference_cut_to_its_budget(
        tmp_path: Path) -> None:
    """combined_postures_easy_first_n8_seq20 stops at half its reference's decisions: the
    reference is scored on its checkpoints up to that budget, not on its late ones."""
    runs, out = tmp_path / "runs", tmp_path / "reports"
    for seed, late in enumerate((80, 90, 100)):
        _run(runs, "combined_postures_easy_first_n8", seed, [10, 20, 20, 30, 30] + [late] * 5)
        _run(runs, "combined_postures_easy_first_n8_seq20", seed, [10, 20, 20, 30, 30])
    assert main(["report", "--runs", str(runs), "--out", str(out), "--only", "ablations"]) == 0
    row = next(line for line in (out / "ablations.md").read_text().splitlines()
               if line.startswith("| combined_postures_easy_first_n8_seq20"))
    assert "combined_postures_easy_first_n8 (both at 5,000)" in row and "| +0 [" in row
    assert "moves" not in row


def test_the_checkpoint_spread_of_the_win_rate_shows_a_policy_that_flips(
        tmp_path: Path) -> None:
    """A run whose last checkpoints win 0 and then 100 of 100 rounds against the expert (and
    draw every round against `straight`) has a spread of 70.7 points against the expert and
    0 against `straight`: 35 averaged; one that wins the same every time has none."""
    runs, out = tmp_path / "runs", tmp_path / "reports"
    for seed in range(3):
        _run(runs, "paper", seed, [50] * 8 + [0, 100])  # final window: the last 2 of 10
        _run(runs, "combined", seed, [50] * 10)
    assert main(["report", "--runs", str(runs), "--out", str(out), "--only", "ablations"]) == 0
    text = (out / "ablations.md").read_text()
    header = next(line for line in text.splitlines() if line.startswith("| variant"))
    column = [cell.strip() for cell in header.split("|")].index("win % sd over checkpoints")
    cells = {line.split("|")[1].strip(): line.split("|")[column].strip()
             for line in text.splitlines() if line.startswith(("| paper", "| combined"))}
    assert cells == {"paper": "35", "combined": "0"}
    per_run = pd.read_csv(out / "tables" / "ablations_per_run.csv")
    flips = per_run[(per_run.variant == "paper") & (per_run.opponent == "expert")]
    assert flips["win_sd"].to_numpy() == pytest.approx([0.5**0.5] * 3)


def test_the_growth_table_gives_win_percent_by_stage_of_training(tmp_path: Path) -> None:
    """A default-reading row (named in the experiment's ``growth_of``) whose ten checkpoints
    win 0, 10, ..., 90 (+ the seed) of 100 against the expert and draw against `straight`:
    the five stages hold two checkpoints each, the last column the last checkpoint."""
    runs, out = tmp_path / "runs", tmp_path / "reports"
    variant = "combined_postures_easy_first_n8_energy"
    for seed in range(3):
        _run(runs, variant, seed, [10 * k + seed for k in range(10)])
    assert main(["report", "--runs", str(runs), "--out", str(out), "--only", "ablations"]) == 0
    text = (out / "ablations.md").read_text()
    section = text.split(f"## How win % grows with training: {variant}")[1]
    lines = [line for line in section.splitlines() if line.startswith("|")]
    header = [cell.strip() for cell in lines[0].split("|")[1:-1]]
    assert header == ["algorithm", "vs", "seeds", "0–2,000", "2,000–4,000", "4,000–6,000",
                      "6,000–8,000", "8,000–10,000", "at 10,000"]
    rows = {row[1]: row for row in ([cell.strip() for cell in line.split("|")[1:-1]]
                                    for line in lines[2:])}
    # stage k: checkpoints 2k+1 and 2k+2 win 20k + 5 (+ seed 0, 1, 2: mean +1)
    assert [cell.split(" [")[0] for cell in rows["expert"][3:]] == ["6", "26", "46", "66",
                                                                    "86", "91"]
    assert rows["expert"][2] == "3" and rows["expert"][3].startswith("6 [")
    assert [cell for cell in rows["straight"][3:]] == ["0"] * 6
    # "all" averages the expert and `straight`
    assert rows["all"][8].split(" [")[0] == "46"  # 91 / 2 = 45.5, rounded half to even
