"""``bench play``: counts printed, JSON summary, Tacview export, clear errors, reproducibility."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from benchmark.cli import main
from benchmark.matches.play import play_match
from envs.outcomes import REASON_KILL
from envs.tacview import read_acmi, round_record_from_acmi


def test_prints_the_score_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["play", "--scenario", "fig9c", "--red", "expert", "--blue", "straight",
                 "--rounds", "3", "--seed", "0"]) == 0
    out = capsys.readouterr().out
    for word in ("wins", "losses", "draws", "crashes", "expert", "straight", "kill rate",
                 "mean round length"):
        assert word in out


def test_json_counts_add_up(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["play", "--blue", "random", "--rounds", "4", "--seed", "3", "--json", "-"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["red_wins"] + summary["blue_wins"] + summary["draws"] == 4
    assert sum(summary["end_reasons"].values()) == 4
    assert summary["kill_rate"] == summary["kills"] / 4
    assert summary["red_crashes"] <= summary["blue_wins"]


def test_acmi_round_is_parseable(tmp_path: Path) -> None:
    path = tmp_path / "round.acmi"
    assert main(["play", "--scenario", "fig9a", "--blue", "straight", "--rounds", "2",
                 "--acmi", str(path), "--acmi-round", "1"]) == 0
    parsed = read_acmi(path)
    assert len(parsed.objects) == 2
    record = round_record_from_acmi(parsed)
    assert record.states.shape[1:] == (2, 7)
    assert record.times[-1] > 10.0
    # the recorded round matches the one played in the batch
    played = play_match("fig9a", "expert", "straight", rounds=2, seed=0, record_round=1)
    assert record.times[-1] == pytest.approx(played.length_s[1], abs=1e-3)
    kinds = [event.kind for event in played.record.events]
    if played.end_reason[1] == REASON_KILL:  # 3 health: 3 hits, the kill at the third's time
        assert kinds[-1] == "kill" and kinds.count("hit") == 3
        assert played.record.events[-1].t == played.record.events[-2].t


def test_same_seed_same_result() -> None:
    a = play_match("fig9b", "evade", "random", rounds=3, seed=5)
    b = play_match("fig9b", "evade", "random", rounds=3, seed=5)
    np.testing.assert_array_equal(a.outcome, b.outcome)
    np.testing.assert_array_equal(a.length_s, b.length_s)


def test_bad_arguments_are_named(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["play", "--rounds", "1", "--weapon-zone", "laser"]) == 2
    err = capsys.readouterr().err
    assert "laser" in err and "calibrated" in err and "literal" in err
    with pytest.raises(SystemExit):
        main(["play", "--red", "ace"])
    assert "invalid choice" in capsys.readouterr().err
    assert main(["play", "--rounds", "2", "--acmi", "x.acmi", "--acmi-round", "5"]) == 2
    assert "--acmi-round" in capsys.readouterr().err
    assert main(["play", "--rounds", "2", "--trace", "x.csv", "--trace-round", "2"]) == 2
    assert "--trace-round must be in 0..1" in capsys.readouterr().err


def test_trace_is_the_round_played_decision_by_decision(tmp_path: Path) -> None:
    import pandas as pd

    from benchmark.matches.trace import TRACE_COLUMNS
    from envs.layout import MANEUVER_NAMES

    path = tmp_path / "round.csv"
    assert main(["play", "--scenario", "fig9c", "--red", "expert", "--blue", "straight",
                 "--rounds", "3", "--trace", str(path), "--trace-round", "2"]) == 0
    trace = pd.read_csv(path)
    played = play_match("fig9c", "expert", "straight", rounds=3, seed=0)
    assert tuple(trace.columns) == TRACE_COLUMNS
    # one row per decision of round 2, one second apart, ending when the round ended
    assert len(trace) == int(np.ceil(played.length_s[2] - 1e-9))
    np.testing.assert_allclose(np.diff(trace["time_s"].to_numpy())[:-1], 1.0, atol=1e-9)
    assert trace["time_s"].iloc[-1] == pytest.approx(played.length_s[2])
    assert (trace["outcome"].iloc[:-1] == "ongoing").all()
    assert trace["outcome"].iloc[-1] == ("ongoing", "red_win", "blue_win", "draw")[
        played.outcome[2]]
    assert trace["red_hits"].sum() == played.hits[2, 0]
    assert trace["blue_hits"].sum() == played.hits[2, 1]
    assert set(trace["red_action"]) <= set(MANEUVER_NAMES)
    assert (trace["blue_action"] == "steady").all()  # `straight` flies trim throughout
    # health counts down by the opponent's hits
    assert (3 - trace["blue_health"]).equals(trace["red_hits"].cumsum())
    # tracing does not change the match
    traced = play_match("fig9c", "expert", "straight", rounds=3, seed=0, trace_round=2)
    np.testing.assert_array_equal(traced.outcome, played.outcome)
    np.testing.assert_array_equal(traced.length_s, played.length_s)


def test_perturbed_postures_move_each_round_within_the_spread(
        capsys: pytest.CaptureFixture[str]) -> None:
    """`--perturbed`: every side's start moves by at most POSTURE_SPREAD in each of x, y,
    height, speed and heading, differently per round and alike per seed, so `straight`
    against `straight`, whose rounds from the fixed posture all replay one trajectory,
    plays rounds of different lengths."""
    from benchmark.matches.play import POSTURE_SPREAD, perturbed
    from envs.core import DogfightCore
    from envs.layout import PSI, H, V, X, Y
    from envs.scenario import load_scenario

    fig9c = load_scenario("fig9c")
    core = DogfightCore(perturbed(fig9c), n_rounds=40)
    core.reset(seeds=list(range(40)))
    offsets = core.state - fig9c.initial_states()
    s = POSTURE_SPREAD
    for index, spread in ((X, s.position_m), (Y, s.position_m), (H, s.altitude_m),
                          (V, s.speed_mps), (PSI, np.radians(s.heading_deg))):
        column = offsets[:, :, index]
        assert np.all(np.abs(column) <= spread + 1e-9)
        assert column.std() > spread / 4  # uniform on +-spread: std = spread / sqrt(3)
    fixed = play_match(fig9c, "straight", "straight", rounds=8, seed=0)
    assert np.unique(fixed.length_s).size == 1
    moved = play_match(perturbed(fig9c), "straight", "straight", rounds=8, seed=0)
    assert np.unique(moved.length_s).size > 1
    again = play_match(perturbed(fig9c), "straight", "straight", rounds=8, seed=0)
    np.testing.assert_array_equal(moved.length_s, again.length_s)
    assert main(["play", "--red", "straight", "--blue", "straight", "--perturbed",
                 "--rounds", "8", "--json", "-"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["scenario"] == "fig9c+perturbed"
    assert summary["mean_length_s"] == pytest.approx(float(moved.length_s.mean()))
