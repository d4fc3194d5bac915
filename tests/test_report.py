"""`bench report` on hand-made run directories whose statistics are known exactly.

Fig. 11 (9c, 10 checkpoints at 1000..10000 steps, 80 training episodes apart; too few
checkpoints to smooth):
- DQN, 2 seeds: 0 wins vs expert for 5 checkpoints then 40: final win rate 0.40, both
  seeds; converged at the 6th checkpoint, which is episode 400 for seed 0 and 410 for
  seed 1 (its episodes are offset by 10).
- DDQN, 4 seeds: constant 10, 20, 30, 90 wins: finals 0.1..0.9, IQM 0.25, converged at
  the first checkpoint (episode 0).
- LSTM-DQN, 2 seeds: constant 45 wins. LSTM-DQN-HER, 2 seeds: 0 then 50 wins.
- Dueling DQN: one unfinished run (no markers) that must be left out.
Fig. 10 (9a, 9b; LSTM-DQN and LSTM-DQN-HER, 2 seeds, 100 episodes): normalised return 0
then 1 from episode 51 (HER in 9b: from episode 21); smoothed over 5 % of the episodes
(5) it enters the band 4 episodes later (55, and 25). One LSTM-DQN seed in 9a stops at
episode 90: both seeds are cut to 90 episodes, smoothed over 4, and converge at 54.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import types
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from benchmark.commands import report as report_command
from benchmark.experiments.runs import EPISODE_COLUMNS, RunPaths, step_name
from benchmark.reporting import report, stats, tables
from benchmark.reporting.figures import plot_fig10
from benchmark.reporting.results import load_results

OPPONENTS = ("expert", "pursuit", "evade", "straight", "random")
PAPER = types.SimpleNamespace(
    win_rate_vs_expert={"dqn": 0.40, "ddqn": 0.43, "dueling_dqn": 0.45, "lstm_dqn": 0.52,
                        "lstm_dqn_her": 0.60},
    convergence_episode=types.SimpleNamespace(
        fig11={"dqn": 400, "ddqn": 300, "dueling_dqn": 300, "lstm_dqn": 180,
               "lstm_dqn_her": 150},
        fig10={"9a": {"lstm_dqn_her": 600, "lstm_dqn": 700},
               "9b": {"lstm_dqn_her": 250, "lstm_dqn": 300}}),
    hardware="one test CPU",
    source={"win_rate_vs_expert": "Fig. 11 text", "convergence_episode": "Section 5",
            "convergence_episode.fig10": "Fig. 10 text"},
)
MANIFEST = {"profile": "smoke", "seeds": [0, 1],
            "command": "bench reproduce fig10 fig11 fig12 --profile smoke --seeds 0 1",
            "wall_s": 3723.0, "machine": {"cpu": "Test CPU", "gpu": None},
            "started_utc": "2026-01-01T00:00:00Z", "finished_utc": "2026-01-01T01:02:03Z"}


def _write(path: Path, obj: Any) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(obj), encoding="utf-8")


def _episodes(paths: RunPaths, normalised: list[float]) -> None:
    n = len(normalised)
    frame = pd.DataFrame({column: np.zeros(n) for column in EPISODE_COLUMNS})
    frame["episode"] = np.arange(1, n + 1)
    frame["timesteps"] = 100 * frame["episode"]
    frame["normalised_return"] = normalised
    frame["return"] = 10.0 * np.asarray(normalised)
    frame["length"] = 100
    frame["outcome"] = ["win" if v > 0.5 else "loss" for v in normalised]
    frame["end_reason"] = "kill"
    paths.root.mkdir(parents=True, exist_ok=True)
    frame.to_csv(paths.episodes_csv, index=False)


def _run(root: Path, experiment: str, algo: str, scenario: str, seed: int,
         normalised: list[float], wins: dict[str, list[int]], episodes: list[int],
         finished: bool = True) -> None:
    paths = RunPaths.of(root, experiment, algo, scenario, seed)
    _write(paths.config, {"experiment": experiment, "algo": algo, "scenario": scenario,
                          "seed": seed, "profile": "smoke", "opponent": "expert",
                          "evaluation": {"opponents": list(wins), "rounds": 100, "seed": 7}})
    _episodes(paths, normalised)
    n_checkpoints = len(next(iter(wins.values())))
    for i in range(n_checkpoints):
        timesteps = 1000 * (i + 1)
        _write(paths.checkpoint_meta(timesteps), {"timesteps": timesteps,
                                                  "episodes": episodes[i]})
        opponents = {name: {"wins": w[i], "losses": 100 - w[i] - 1, "draws": 1,
                            "hits_red": 3 * w[i], "hits_blue": 5,
                            "kill_times_s": [10.0, 20.0] if w[i] else [],
                            "mean_length": 150.0, "crashes_red": 0}
                     for name, w in wins.items()}
        _write(paths.evaluation(timesteps), {"checkpoint": step_name(timesteps),
                                             "timesteps": timesteps, "episodes": episodes[i],
                                             "rounds": 100, "seed": 7, "opponents": opponents})
    if finished:
        _write(paths.train_done, {"wall_s": 60.0, "timesteps": 1000 * n_checkpoints,
                                  "episodes": len(normalised),
                                  "finished_utc": "2026-01-01T00:30:00Z"})
        _write(paths.eval_done, {"checkpoints": n_checkpoints})


def _fig11_wins(expert: list[int]) -> dict[str, list[int]]:
    return {"expert": expert, **{name: [70] * 10 for name in OPPONENTS[1:]}}


def make_runs(root: Path) -> Path:
    step_wins = [0] * 5 + [40] * 5
    ten = [0.5] * 20
    base = [80 * i for i in range(10)]
    for seed, offset in ((0, 0), (1, 10)):
        _run(root, "fig11", "dqn", "fig9c", seed, ten, _fig11_wins(step_wins),
             [e + offset for e in base])
        _run(root, "fig11", "lstm_dqn", "fig9c", seed, ten, _fig11_wins([45] * 10), base)
        _run(root, "fig11", "lstm_dqn_her", "fig9c", seed, ten,
             _fig11_wins([0] * 5 + [50] * 5), base)
    for seed, wins in enumerate((10, 20, 30, 90)):
        _run(root, "fig11", "ddqn", "fig9c", seed, ten, _fig11_wins([wins] * 10), base)
    _run(root, "fig11", "dueling_dqn", "fig9c", 0, ten, _fig11_wins([99] * 10), base,
         finished=False)
    step = [0.0] * 50 + [1.0] * 50
    for scenario in ("fig9a", "fig9b"):
        for algo in ("lstm_dqn", "lstm_dqn_her"):
            for seed in (0, 1):
                series = step
                if scenario == "fig9b" and algo == "lstm_dqn_her":
                    series = [0.0] * 20 + [1.0] * 80
                if scenario == "fig9a" and algo == "lstm_dqn" and seed == 1:
                    series = step[:90]
                _run(root, "fig10", algo, scenario, seed, series, {"expert": [30, 30]},
                     [40, 80])
    _write(root / "manifest.json", MANIFEST)
    return root


def _fake_trajectories(monkeypatch: pytest.MonkeyPatch, calls: list) -> None:
    module = types.ModuleType("benchmark.reporting.trajectories")

    def write_fig12(roots: list[Path], out: Path, reading: str = "paper") -> list[dict]:
        runs_root = roots[0]
        calls.append((Path(runs_root), Path(out), reading))
        entries = []
        for scenario, letter in (("fig9a", "a"), ("fig9b", "b")):
            figure = Path(out) / "figures" / f"fig12{letter}.png"
            acmi = Path(out) / "acmi" / f"fig12{letter}.acmi"
            for path in (figure, acmi):
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_bytes(b"x")
            run = RunPaths.of(runs_root, "fig10", "lstm_dqn_her", scenario, 0).root
            entries.append({"scenario": scenario, "run": str(run),
                            "checkpoint": str(run / "checkpoints" / "step_0002000.zip"),
                            "figure": figure, "acmi": acmi, "outcome": "win",
                            "duration_s": 42.5, "wins_vs_expert": 30})
        return entries

    module.write_fig12 = write_fig12  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "benchmark.reporting.trajectories", module)


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_runs(tmp_path_factory.mktemp("runs"))


@pytest.fixture(scope="module")
def built(runs: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list]:
    calls: list = []
    with pytest.MonkeyPatch.context() as monkeypatch:
        _fake_trajectories(monkeypatch, calls)
        out = tmp_path_factory.mktemp("reports")
        path = report.build_report(runs, out, paper=PAPER)
    return path, calls


def test_load_results_lists_unfinished_runs_but_leaves_out_their_data(runs: Path) -> None:
    results = load_results(runs)
    assert len(results.runs) == 2 * 3 + 4 + 1 + 8
    unfinished = results.runs[~results.runs["trained"]]
    assert list(unfinished["algo"]) == ["dueling_dqn"]
    assert "dueling_dqn" not in set(results.episodes["algo"])
    assert "dueling_dqn" not in set(results.evaluations["algo"])
    assert results.manifest == MANIFEST
    row = results.evaluations_of("fig11", "fig9c", "dqn", "expert")
    row = row[(row["seed"] == 1) & (row["timesteps"] == 10000)].iloc[0]
    assert (row["wins"], row["losses"], row["draws"], row["rounds"]) == (40, 59, 1, 100)
    assert row["win_rate"] == 0.4 and row["episodes"] == 730
    assert row["mean_kill_time_s"] == 15.0 and row["hits_red"] == 120
    first = results.evaluations_of("fig11", "fig9c", "dqn", "expert").iloc[0]
    assert math.isnan(first["mean_kill_time_s"])
    assert len(results.episodes_of("fig10", "fig9a", "lstm_dqn")) == 190


def test_load_results_of_a_missing_root_is_empty(tmp_path: Path) -> None:
    results = load_results(tmp_path / "nothing")
    assert results.runs.empty and results.episodes.empty and results.evaluations.empty
    assert results.manifest == {}


def test_win_rate_table(runs: Path) -> None:
    table = tables.win_rate_table(load_results(runs))
    fig11 = table[(table["experiment"] == "fig11") & (table["opponent"] == "expert")]
    assert list(fig11["algo"]) == ["dqn", "ddqn", "lstm_dqn", "lstm_dqn_her"]
    dqn = fig11.iloc[0]
    assert dqn["mean"] == pytest.approx(0.4)
    assert dqn["ci_low"] == dqn["ci_high"] == pytest.approx(0.4)
    assert dqn["n_seeds"] == 2 and "iqm" not in table
    ddqn = fig11.iloc[1]
    assert ddqn["mean"] == pytest.approx(0.375)
    assert 0.1 <= ddqn["ci_low"] < 0.375 < ddqn["ci_high"] <= 0.9
    assert ddqn["n_seeds"] == 4
    pursuit = table[(table["opponent"] == "pursuit") & (table["algo"] == "lstm_dqn")]
    assert pursuit.iloc[0]["mean"] == pytest.approx(0.7)
    fig10 = table[table["experiment"] == "fig10"]
    assert set(fig10["scenario"]) == {"fig9a", "fig9b"}
    assert np.allclose(fig10["mean"], 0.3)


def test_convergence_table(runs: Path) -> None:
    table = tables.convergence_table(load_results(runs)).set_index(["figure", "scenario",
                                                                    "algo"])
    dqn = table.loc[("fig11", "fig9c", "dqn")]
    assert dqn["mean"] == 405.0 and (dqn["ci_low"], dqn["ci_high"]) == (400.0, 410.0)
    assert table.loc[("fig11", "fig9c", "lstm_dqn_her"), "mean"] == 400.0
    ddqn = table.loc[("fig11", "fig9c", "ddqn")]
    assert (ddqn["mean"], ddqn["ci_low"], ddqn["ci_high"], ddqn["n_seeds"]) == (0, 0, 0, 4)
    assert table.loc[("fig10", "fig9a", "lstm_dqn"), "mean"] == 54.0
    assert table.loc[("fig10", "fig9a", "lstm_dqn_her"), "mean"] == 55.0
    assert table.loc[("fig10", "fig9b", "lstm_dqn"), "mean"] == 55.0
    her_9b = table.loc[("fig10", "fig9b", "lstm_dqn_her")]
    assert (her_9b["mean"], her_9b["ci_low"], her_9b["ci_high"]) == (25.0, 25.0, 25.0)
    assert ("fig11", "fig9c", "dueling_dqn") not in table.index
    # the level each series settles at: the mean of its last CONVERGENCE_TAIL
    assert table.loc[("fig10", "fig9a", "lstm_dqn"), "level"] == pytest.approx(1.0)
    assert table["level"].notna().all()


def test_fig10_series_keeps_only_episodes_every_seed_reached(runs: Path) -> None:
    episodes, smoothed, seeds = tables.fig10_series(load_results(runs), "fig9a", "lstm_dqn")
    assert seeds == [0, 1] and smoothed.shape == (2, 90)
    np.testing.assert_array_equal(episodes, np.arange(1, 91))
    assert smoothed[0, 50] == pytest.approx(0.25) and smoothed[0, 53] == 1.0


def test_probability_of_improvement_table(runs: Path) -> None:
    table = tables.probability_of_improvement_table(load_results(runs)).set_index(
        ["row", "column"])
    assert len(table) == 4 * 3
    her = table.loc[("lstm_dqn_her", "dqn")]
    assert (her["probability"], her["ci_low"], her["ci_high"]) == (1.0, 1.0, 1.0)
    assert table.loc[("dqn", "lstm_dqn_her"), "probability"] == 0.0
    assert table.loc[("dqn", "ddqn"), "probability"] == 0.75
    assert table.loc[("lstm_dqn", "lstm_dqn_her"), "probability"] == 0.0
    assert ("dqn", "dqn") not in table.index


def test_report_writes_every_file(built: tuple[Path, list]) -> None:
    path, calls = built
    out = path.parent
    assert path.name == "REPORT.md" and len(calls) == 1 and calls[0][2] == "paper"
    figures = {p.name for p in (out / "figures").iterdir()}
    assert figures == {"fig10a.png", "fig10b.png", "fig11a.png", "fig11b.png", "fig11d.png",
                       "fig11e.png", "fig11_overlay.png", "fig12a.png", "fig12b.png"}
    for name in figures - {"fig12a.png", "fig12b.png"}:
        assert (out / "figures" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    written = {p.name for p in (out / "tables").iterdir()}
    assert written == {f"{n}.{e}" for n in ("win_rates", "convergence",
                                             "probability_of_improvement", "aggregate_iqm")
                       for e in ("csv", "md")}
    assert not [p for p in out.rglob(".*") if p.is_file()]  # no temporary file left behind
    csv = pd.read_csv(out / "tables" / "win_rates.csv")
    assert len(csv) == 4 * 5 + 2 * 2


def test_report_compares_with_the_paper(built: tuple[Path, list]) -> None:
    text = built[0].read_text(encoding="utf-8")
    assert ("| Fig. 11 win rate vs expert, DQN | 40.0 % | 40.0 % | [40.0 %, 40.0 %] | 2 | yes |"
            in text)
    assert ("| Fig. 11 win rate vs expert, LSTM-DQN-HER | 60.0 % | 50.0 % | [50.0 %, 50.0 %] "
            "| 2 | no |") in text
    assert "| Fig. 11 win rate vs expert, Dueling DQN | 45.0 % | – | – | 0 | n/a |" in text
    assert ("| Fig. 11 convergence episode, DQN | 400.0 | 405.0 | [400.0, 410.0] | 2 of 2 | yes |"
            in text)
    assert "| Fig. 11 convergence episode, DDQN | 300.0 | 0.0 | [0.0, 0.0] | 4 of 4 | no |" in text
    assert "| Fig. 10 convergence episode, LSTM-DQN-HER, 9b | 250.0 | 25.0 | [25.0, 25.0]" in text
    assert "| Fig. 10 convergence episode, LSTM-DQN, 9a | 700.0 | 54.0 | [54.0, 54.0]" in text
    assert "[40.0 %, 40.0 %] | 2 | yes | – | Fig. 11 text |" in text
    assert "| 4 of 4 | no | 37.5 wins / 100 | Section 5 |" in text
    assert "| 2 of 2 | no | return 1.000 | Fig. 10 text |" in text
    assert report.AGREEMENT_RULE in text and "The paper's hardware: one test CPU." in text


def test_report_header_links_and_missing_parts(built: tuple[Path, list], runs: Path) -> None:
    text = built[0].read_text(encoding="utf-8")
    assert MANIFEST["command"] in text and "bench report --runs" in text
    assert "- profile: smoke" in text and "- seeds: 0 1" in text
    assert "cpu: Test CPU" in text and "3723 s (1 h 02 min 03 s)" in text
    for name in ("fig10a", "fig10b", "fig11a", "fig11e", "fig11_overlay", "fig12a", "fig12b"):
        assert f"](figures/{name}.png)" in text
    assert "](acmi/fig12a.acmi)" in text
    assert "Missing: no evaluated fig11 runs of Dueling DQN." in text
    assert "fig11/dueling_dqn/fig9c/seed_0" in text
    assert "| LSTM-DQN-HER | DQN | 1.000 | 1.000 | 1.000 |" in text
    assert "| fig9a | fig10/lstm_dqn_her/fig9a/seed_0 | step_0002000 | win | 42.5 | 30 |" in text
    # the ablation rounds' findings sit beside Fig. 11, refreshable on their own
    findings = text.index("<!-- begin ablation findings -->")
    assert text.index("fig11_overlay.png") < findings < text.index("### Fig. 12")
    assert "Not read: no ablation runs are stored." in text


def test_report_of_nothing_says_missing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "benchmark.reporting.trajectories",
                        types.ModuleType("benchmark.reporting.trajectories"))
    path = report.build_report(tmp_path / "runs", tmp_path / "out", paper=PAPER)
    text = path.read_text(encoding="utf-8")
    assert "No runs were found." in text
    assert "Missing: no finished fig10 runs from fig9a." in text
    assert "Missing: no finished fig10 LSTM-DQN-HER runs to fly." in text
    assert "| Fig. 11 win rate vs expert, DQN | 40.0 % | – | – | 0 | n/a |" in text
    assert not (tmp_path / "out" / "figures").exists()
    assert (tmp_path / "out" / "tables" / "win_rates.csv").is_file()


def test_fig12_is_skipped_with_a_note_while_its_module_lacks_it(
        runs: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "benchmark.reporting.trajectories",
                        types.ModuleType("benchmark.reporting.trajectories"))
    monkeypatch.setattr(report, "plot_fig11_panel", lambda *a: None)
    monkeypatch.setattr(report, "plot_fig10", lambda *a: None)
    text = report.build_report(runs, tmp_path, paper=PAPER).read_text(encoding="utf-8")
    assert "Not generated: AttributeError" in text


def test_command_line(runs: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                      capsys: pytest.CaptureFixture[str]) -> None:
    calls: list = []
    _fake_trajectories(monkeypatch, calls)
    seen: list = []
    monkeypatch.setattr(report_command, "build_report",
                        lambda runs_root, out, paper_runs=None, reading=None:
                        seen.append((runs_root, out, reading)) or out / "REPORT.md")
    parser = argparse.ArgumentParser()
    report_command.add_arguments(parser)
    args = parser.parse_args(["--runs", str(runs), "--out", str(tmp_path)])
    assert report_command.run(args) == 0
    assert seen == [([runs], tmp_path, None)]
    args = parser.parse_args(["--runs", str(runs), "--out", str(tmp_path), "--reading", "paper"])
    assert report_command.run(args) == 0
    assert seen[-1] == ([runs], tmp_path, "paper")
    assert "REPORT.md" in capsys.readouterr().out
    defaults = parser.parse_args([])
    assert (defaults.runs, defaults.out) == ([Path("runs")], Path("reports"))
    several = parser.parse_args(["--runs", str(runs), str(tmp_path / "committed")])
    assert several.runs == [runs, tmp_path / "committed"]


def test_figures_are_deterministic(runs: Path, tmp_path: Path) -> None:
    results = load_results(runs)
    first = plot_fig10(results, "fig9a", tmp_path / "a.png")
    second = plot_fig10(results, "fig9a", tmp_path / "b.png")
    assert first is not None and second is not None
    assert first.read_bytes() == second.read_bytes()
    assert plot_fig10(results, "fig9z", tmp_path / "c.png") is None
    assert not (tmp_path / "c.png").exists()


def test_paper_values_come_from_the_stored_claims(tmp_path: Path) -> None:
    paper, note = report._load_paper()
    assert note is None
    empty = load_results(tmp_path)
    claims = report.claims_table(paper, tables.win_rate_table(empty),
                                 tables.convergence_table(empty))
    assert len(claims) == 5 + 5 + 4
    assert set(claims["agrees"]) == {"n/a"}
    assert claims.iloc[0]["paper"] == "40.0 %"


def test_missing_paper_values_are_reported_not_compared(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "benchmark.experiments.configs", None)
    text = report.build_report(tmp_path / "runs", tmp_path / "out").read_text(encoding="utf-8")
    assert "Not compared: the paper's values could not be loaded (ModuleNotFoundError" in text


def test_aggregate_pools_opponents_and_seeds(runs: Path) -> None:
    """The IQM over (opponent, seed) scores is a statistic of the pool, not of 3 seeds."""
    results = load_results(runs)
    per_seed = tables.final_win_rates(results)
    aggregate = tables.aggregate_table(results)
    row = aggregate[(aggregate["experiment"] == "fig11") & (aggregate["algo"] == "ddqn")].iloc[0]
    pooled = per_seed[(per_seed["experiment"] == "fig11") & (per_seed["algo"] == "ddqn")]
    assert row["n_scores"] == len(pooled) and row["n_opponents"] == pooled["opponent"].nunique()
    assert row["iqm"] == pytest.approx(stats.iqm(pooled["final_win_rate"]))
    assert row["mean"] == pytest.approx(pooled["final_win_rate"].mean())
    assert row["ci_low"] <= row["iqm"] <= row["ci_high"]


def test_stratified_bootstrap_keeps_each_task_s_runs_apart() -> None:
    # Two tasks: one always 0, one always 1; resampling within tasks cannot move the IQM.
    assert stats.stratified_bootstrap_iqm_ci([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]) == (0.5, 0.5)
    low, high = stats.stratified_bootstrap_iqm_ci([[0.0, 0.2, 0.4], [0.6, 0.8, 1.0]])
    assert 0.0 < low < 0.5 < high < 1.0
