"""The ablation rounds' pre-registered findings: validated on load, read against the stored
runs with the round's own side of 0, and written into REPORT.md beside Fig. 11."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
import yaml

from benchmark.cli import main
from benchmark.experiments.configs import ConfigError, Finding, load_experiment
from benchmark.reporting.ablations import welch_interval
from benchmark.reporting.findings import (
    HOLDS,
    NOT_READ,
    NOT_SEPARATED,
    OPPOSITE,
    SECTION_KEY,
    SEPARATED,
    findings_body,
    findings_table,
    outcome,
)
from benchmark.reporting.report_file import marked_section
from envs.scenario import config_dir
from tests.test_ablation_report import _run


def _finding(**changes: object) -> Finding:
    fields = {"rounds": [7], "algorithm": "dqn", "variant": "combined", "against": "paper",
              "opponent": "expert", "expect": "above", "reading": "combined helps"}
    return Finding(**{**fields, **changes})


def _scores(ours: list[float], theirs: list[float]) -> pd.DataFrame:
    rows = [{"variant": variant, "algo": "dqn", "seed": seed, "opponent": opponent,
             "win": win if opponent == "expert" else 0.0, "loss": 0.0, "kill": 0.0,
             "crash": 0.0}
            for variant, wins in (("combined", ours), ("paper", theirs))
            for seed, win in enumerate(wins) for opponent in ("expert", "straight")]
    return pd.DataFrame(rows)


def test_outcome_reads_the_interval_on_the_rounds_side() -> None:
    assert outcome(0.05, 0.3, "above") == HOLDS
    assert outcome(-0.3, -0.05, "below") == HOLDS
    assert outcome(0.05, 0.3, "below") == OPPOSITE
    assert outcome(-0.3, -0.05, "above") == OPPOSITE
    assert outcome(-0.1, 0.3, "above") == NOT_SEPARATED
    assert outcome(float("nan"), float("nan"), "above") == NOT_READ
    # a reading that rests on a difference not being separated
    assert outcome(-0.1, 0.3, "spans") == HOLDS
    assert outcome(0.05, 0.3, "spans") == SEPARATED
    assert outcome(-0.3, -0.05, "spans") == SEPARATED


def test_the_table_recomputes_the_welch_difference_per_seed() -> None:
    ours, theirs = [0.5, 0.6, 0.7], [0.1, 0.2, 0.3]
    table = findings_table(_scores(ours, theirs), [_finding(), _finding(expect="below"),
                                                   _finding(opponent="straight"),
                                                   _finding(opponent="straight", expect="spans")])
    difference, low, high = welch_interval(ours, theirs)
    assert table.loc[0, "Δ (Welch 95 %)"] == (
        f"{100 * difference:+.0f} [{100 * low:+.0f}, {100 * high:+.0f}]")
    assert list(table["outcome"]) == [HOLDS, OPPOSITE, NOT_SEPARATED, HOLDS]
    assert list(table["expected"]) == ["above 0", "below 0", "above 0", "spans 0"]
    assert "(60 %, 3 seeds)" in table.loc[0, "variant"]
    # "all" is each seed's mean over the opponents: half the expert's difference here
    everything = findings_table(_scores(ours, theirs), [_finding(opponent="all")])
    assert everything.loc[0, "Δ (Welch 95 %)"].startswith("+20 [")


def test_a_side_with_one_seed_is_not_read() -> None:
    table = findings_table(_scores([0.9], [0.1, 0.2]), [_finding()])
    assert table.loc[0, "outcome"] == NOT_READ
    assert "needs 2+ seeds" in table.loc[0, "Δ (Welch 95 %)"]
    assert "Not read" in "\n".join(findings_body(pd.DataFrame(), [_finding()]))


@pytest.mark.parametrize(("change", "message"), [
    ({"variant": "nowhere"}, "findings[0].variant: unknown variant 'nowhere'"),
    ({"against": "combined"}, "findings[0]: variant and against are both 'combined'"),
    ({"opponent": "ace"}, "findings[0].opponent: unknown opponent 'ace'; allowed: all, expert"),
    ({"algorithm": "lstm_dqn"}, "findings[0].algorithm: 'lstm_dqn' is not trained by variant "
                                "'combined'; allowed: dqn"),
    ({"expect": "sideways"}, "findings.0.expect"),
])
def test_a_bad_finding_names_file_field_and_allowed(tmp_path: Path, change: dict,
                                                    message: str) -> None:
    data = yaml.safe_load((config_dir() / "experiments" / "ablations.yaml").read_text())
    data.update(algorithms=["dqn"], evaluation={**data["evaluation"], "opponents": ["expert"]})
    data["variants"] = {"paper": {}, "combined": {"set": {"gamma": 0.99}}}
    data["findings"] = [{"rounds": [1], "algorithm": "dqn", "variant": "combined",
                         "against": "paper", "opponent": "expert", "expect": "above",
                         "reading": "x", **change}]
    data.pop("keep_agents"), data.pop("growth_of")
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as error:
        load_experiment(path)
    assert str(path) in str(error.value) and message in str(error.value)


def test_the_shipped_findings_name_trained_rows() -> None:
    experiment = load_experiment("ablations")
    assert experiment.findings
    assert {(f.variant, f.against) for f in experiment.findings} >= {(
        "combined_postures_easy_first_n8_seq20_energy_factored_rank0_uniform",
        "combined_postures_easy_first_n8_seq20_energy_factored_rank0")}


def test_bench_report_refreshes_the_findings_section_of_an_existing_report(
        tmp_path: Path) -> None:
    runs, out = tmp_path / "runs", tmp_path / "reports"
    for seed in range(2):
        _run(runs, "paper", seed, [0, 10])
    out.mkdir()
    old = marked_section(SECTION_KEY, "stale")
    (out / "REPORT.md").write_text(f"# Report\n\nbefore\n\n{old}\n\nafter\n")
    assert main(["report", "--runs", str(runs), "--out", str(out), "--only", "ablations"]) == 0
    text = (out / "REPORT.md").read_text()
    assert "stale" not in text and text.count(f"<!-- begin {SECTION_KEY} -->") == 1
    assert text.index("before") < text.index("What the ablation rounds found") < text.index(
        "after")
    # the shipped findings name rows these runs do not have: every one is "not read"
    rows = [line for line in text.splitlines() if line.startswith("| ") and "seeds)" in line]
    assert rows and all(f"| {NOT_READ} |" in row for row in rows)
