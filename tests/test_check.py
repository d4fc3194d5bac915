"""``bench check``: the band comparison, the reference updates and file errors, and one
smoke run end to end against the committed reference."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from benchmark.cli import main
from benchmark.experiments.machine import installed_packages, packages_digest
from benchmark.regression.reference import (
    DEFAULT_BANDS,
    CheckError,
    HistoryEntry,
    MetricEntry,
    Moved,
    Reference,
    compare,
    default_reference,
    load_reference,
    metric_kind,
    moved_table,
    packages_note,
    save_reference,
    updated_reference,
    within_band,
)

pytestmark = pytest.mark.xdist_group("smoke")

REPO = Path(__file__).resolve().parents[1]
# this CPU vendor's reference, as bench check picks it
COMMITTED = default_reference("smoke", REPO / "reports" / "reference")
WIN = "fig11/dqn/fig9c/seed_0/final_win_rate/expert"
HITS = "fig10/dqn/fig9a/seed_0/hits_blue"


def _reference(metrics: dict[str, tuple[float | None, float, str]]) -> Reference:
    return Reference(profile="smoke", command="bench check --profile smoke", machine={},
                     created_utc="2026-01-01T00:00:00+00:00", bands={},
                     metrics={name: MetricEntry(value=v, band=b, reason=r)
                              for name, (v, b, r) in metrics.items()})


# -- comparison -------------------------------------------------------------------------------
def test_within_band_passes_and_outside_fails() -> None:
    assert within_band(0.30, 0.35, 0.1)
    assert within_band(0.30, 0.25, 0.1)
    assert not within_band(0.30, 0.45, 0.1)
    assert not within_band(0.30, 0.15, 0.1)


def test_band_edge_is_inside_despite_binary_rounding() -> None:
    assert 0.4 - 0.3 > 0.1  # the rounding the slack absorbs
    assert within_band(0.3, 0.4, 0.1)
    assert within_band(10.0, 12.0, 2.0)
    assert not within_band(0.3, 0.4001, 0.1)


def test_band_zero_needs_the_same_bits() -> None:
    assert within_band(0.45971738058211975, 0.45971738058211975, 0.0)
    assert not within_band(0.45971738058211975, math.nextafter(0.45971738058211975, 1.0), 0.0)


def test_nan_matches_only_nan() -> None:
    assert within_band(math.nan, math.nan, 0.0)
    assert not within_band(math.nan, 12.0, 100.0)
    assert not within_band(12.0, math.nan, 100.0)


def test_compare_lists_only_what_moved_with_its_band_and_reason() -> None:
    reference = _reference({WIN: (0.2, 0.05, "binomial spread"), HITS: (24.0, 0.0, "exact")})
    assert compare(reference, {WIN: 0.24, HITS: 24.0}) == []
    (moved,) = compare(reference, {WIN: 0.3, HITS: 24.0})
    assert (moved.name, moved.reference, moved.measured, moved.band, moved.reason) == (
        WIN, 0.2, 0.3, 0.05, "binomial spread")


def test_missing_and_new_metrics_count_as_moved() -> None:
    reference = _reference({WIN: (0.2, 0.05, "spread"), HITS: (24.0, 0.0, "exact")})
    new = "fig10/dqn/fig9a/seed_0/episodes"
    moved = {m.name: m for m in compare(reference, {WIN: 0.2, new: 20.0})}
    assert set(moved) == {HITS, new}
    assert moved[HITS].measured is None and moved[HITS].reference == 24.0
    assert moved[new].reference is None and moved[new].measured == 20.0


def test_a_stored_null_is_a_nan_that_matches_a_measured_nan() -> None:
    name = "fig10/dqn/fig9b/seed_0/convergence_episode"
    reference = _reference({name: (None, 0.0, "exact")})
    assert compare(reference, {name: math.nan}) == []
    assert [m.name for m in compare(reference, {name: 20.0})] == [name]


def test_moved_table_prints_every_digit_missing_and_nan() -> None:
    table = moved_table([Moved(WIN, 0.45971738058211975, None, 0.0, "exact"),
                         Moved(HITS, math.nan, 24.0, 1.5, "spread"),
                         Moved("new", None, 0.1, None, "not in the reference")])
    lines = table.splitlines()
    assert lines[0] == "| metric | reference | measured | band | reason |"
    assert f"| {WIN} | 0.45971738058211975 | missing | 0 | exact |" in lines
    assert f"| {HITS} | NaN | 24 | 1.5 | spread |" in lines
    assert "| new | missing | 0.1 | – | not in the reference |" in lines


def test_metric_kind_is_the_part_after_the_seed() -> None:
    assert metric_kind(WIN) == "final_win_rate"
    assert metric_kind(HITS) == "hits_blue"
    assert set(DEFAULT_BANDS) == {"final_win_rate", "final_normalised_return",
                                  "convergence_episode", "hits_red", "hits_blue", "episodes"}


# -- updates ----------------------------------------------------------------------------------
def test_update_keeps_bands_reasons_and_history_and_records_what_changed() -> None:
    gone = "fig10/dqn/fig9a/seed_1/hits_blue"
    new = "fig10/dqn/fig9a/seed_0/episodes"
    first = _reference({WIN: (0.2, 0.05, "binomial spread"), HITS: (24.0, 1.0, "widened"),
                        gone: (3.0, 0.0, "exact")})
    first.history.append(HistoryEntry(utc="t0", reason="first", command="c0", changed={}))
    second = updated_reference(first, {WIN: 0.3, HITS: 24.0, new: 20.0}, profile="smoke",
                               reason="new reward", command="bench check --update",
                               machine={"cpu": "x"}, now="2026-02-02T00:00:00+00:00")
    assert second.metrics[WIN] == MetricEntry(value=0.3, band=0.05, reason="binomial spread")
    assert second.metrics[HITS] == MetricEntry(value=24.0, band=1.0, reason="widened")
    assert second.metrics[new] == MetricEntry(value=20.0)  # its kind's band
    assert second.band_of(new) == DEFAULT_BANDS["episodes"]
    assert gone not in second.metrics
    assert [entry.reason for entry in second.history] == ["first", "new reward"]
    last = second.history[-1]
    assert last.changed == {WIN: (0.2, 0.3), new: (None, 20.0), gone: (3.0, None)}
    assert (last.utc, last.command) == ("2026-02-02T00:00:00+00:00", "bench check --update")
    assert second.created_utc == first.created_utc and second.machine == {"cpu": "x"}


def test_first_update_writes_every_metric_with_its_kinds_band(tmp_path: Path) -> None:
    created = updated_reference(None, {WIN: 0.0, HITS: 26.0}, profile="smoke",
                                reason="first reference", command="bench check --update",
                                machine={}, now="t")
    path = save_reference(tmp_path / "ref.json", created)
    loaded = load_reference(path)
    assert loaded == created
    assert loaded.history[0].changed == {HITS: (None, 26.0), WIN: (None, 0.0)}
    assert loaded.metrics[WIN].band is None
    assert loaded.band_of(WIN) == DEFAULT_BANDS["final_win_rate"]
    assert set(loaded.bands) == {"final_win_rate", "hits_blue"}


def test_nan_is_stored_as_null_and_unchanged_nan_is_not_history(tmp_path: Path) -> None:
    name = "fig10/dqn/fig9b/seed_0/convergence_episode"
    first = updated_reference(None, {name: math.nan}, profile="smoke", reason="a",
                              command="c", machine={}, now="t")
    path = save_reference(tmp_path / "ref.json", first)
    assert json.loads(path.read_text())["metrics"][name]["value"] is None
    second = updated_reference(load_reference(path), {name: math.nan}, profile="smoke",
                               reason="b", command="c", machine={}, now="t2")
    assert second.history[-1].changed == {}


def test_update_records_the_package_set_and_what_changed_in_it() -> None:
    first = updated_reference(None, {WIN: 0.0}, profile="smoke", reason="a", command="c",
                              machine={}, now="t", packages={"numpy": "2.4.6", "ray": "2.60.0"})
    assert first.packages == {"numpy": "2.4.6", "ray": "2.60.0"}
    assert first.packages_sha256 == packages_digest(first.packages)
    second = updated_reference(first, {WIN: 0.0}, profile="smoke", reason="lock refresh",
                               command="c", machine={}, now="t2",
                               packages={"numpy": "2.4.6", "ray": "2.61.0", "uv": "0.13.15"})
    assert second.history[-1].changed == {}
    assert second.history[-1].packages_changed == ["ray 2.60.0 -> 2.61.0", "uv - -> 0.13.15"]
    assert second.packages_sha256 != first.packages_sha256


def test_packages_note_says_what_differs_before_any_metric_is_compared() -> None:
    reference = updated_reference(None, {WIN: 0.0}, profile="smoke", reason="a", command="c",
                                  machine={}, now="t", packages={"numpy": "2.4.6"})
    assert packages_note(reference, {"numpy": "2.4.6"}) is None
    note = packages_note(reference, {"numpy": "2.5.0", "scipy": "1.17.1"})
    assert note is not None
    assert "numpy 2.4.6 -> 2.5.0" in note and "scipy - -> 1.17.1" in note
    assert reference.packages_sha256 is not None and reference.packages_sha256[:12] in note
    old = updated_reference(None, {WIN: 0.0}, profile="smoke", reason="a", command="c",
                            machine={}, now="t")
    assert "records no package set" in (packages_note(old, {"numpy": "2.4.6"}) or "")


def test_installed_packages_are_this_environment_without_the_project() -> None:
    import numpy

    here = installed_packages()
    assert here["numpy"] == numpy.__version__
    assert "tzsg3d" not in here and list(here) == sorted(here)


def test_the_committed_reference_records_a_package_set_with_its_digest() -> None:
    committed = load_reference(COMMITTED)
    assert committed.packages, "bench check --update records the installed package set"
    assert committed.packages_sha256 == packages_digest(committed.packages)
    assert committed.packages["torch"] == "2.13.0+cpu"


def test_each_cpu_vendor_may_have_its_own_reference(tmp_path: Path) -> None:
    """bench check compares with <profile>.<vendor>.json where this CPU's vendor has one
    (the same seed differs in its last bits between vendors), else with <profile>.json."""
    (tmp_path / "smoke.json").write_text("{}")
    assert default_reference("smoke", tmp_path, "AuthenticAMD") == tmp_path / "smoke.json"
    (tmp_path / "smoke.AuthenticAMD.json").write_text("{}")
    assert default_reference("smoke", tmp_path, "AuthenticAMD") == (
        tmp_path / "smoke.AuthenticAMD.json")
    assert default_reference("smoke", tmp_path, "GenuineIntel") == tmp_path / "smoke.json"
    committed = REPO / "reports" / "reference"
    assert default_reference("smoke", committed, "AuthenticAMD").name == "smoke.AuthenticAMD.json"
    for vendor in ("GenuineIntel", "AuthenticAMD"):  # both record the same package set
        reference = load_reference(default_reference("smoke", committed, vendor))
        assert reference.packages_sha256 == load_reference(committed / "smoke.json").packages_sha256
        assert set(reference.metrics) == set(load_reference(committed / "smoke.json").metrics)


# -- reference file errors --------------------------------------------------------------------
def test_malformed_reference_names_the_file_and_the_field(tmp_path: Path) -> None:
    good = updated_reference(None, {WIN: 0.0}, profile="smoke", reason="r", command="c",
                             machine={}, now="t").model_dump(mode="json")
    path = tmp_path / "ref.json"
    good["metrics"][WIN]["band"] = -1
    path.write_text(json.dumps(good))
    with pytest.raises(CheckError, match=rf"(?s)ref\.json.*field 'metrics\.{WIN}\.band'"):
        load_reference(path)
    path.write_text(json.dumps({**good, "metrics": {WIN: {"value": 0.0, "reason": "r"}}}))
    with pytest.raises(CheckError, match="band and reason go together"):
        load_reference(path)
    path.write_text(json.dumps({**good, "bands": {}, "metrics": {WIN: {"value": 0.0}}}))
    with pytest.raises(CheckError, match=f"metric '{WIN}' has no band"):
        load_reference(path)
    path.write_text(json.dumps({**good, "profiles": "smoke"}))
    with pytest.raises(CheckError, match="field 'profiles': unknown field"):
        load_reference(path)
    path.write_text("{not json")
    with pytest.raises(CheckError, match="ref.json: not valid JSON"):
        load_reference(path)


def test_cli_usage_errors_exit_2_before_running_anything(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture) -> None:
    runs = tmp_path / "runs"
    assert main(["check", "--update", "--runs", str(runs)]) == 2
    assert "--update needs --reason" in capsys.readouterr().out
    assert main(["check", "--profile", "nope", "--runs", str(runs)]) == 2
    assert "--profile 'nope': unknown profile; allowed: smoke" in capsys.readouterr().out
    bad = tmp_path / "bad.json"
    bad.write_text("[]")
    assert main(["check", "--reference", str(bad), "--runs", str(runs)]) == 2
    assert "bad.json: expected a mapping of fields" in capsys.readouterr().out
    assert not runs.exists()


# -- end to end -------------------------------------------------------------------------------
def _bench(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "benchmark.cli", "check", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=900)


@pytest.fixture(scope="module")
def smoke_runs(smoke_check: tuple[Path, str]) -> tuple[Path, str]:
    """The suite's smoke check (``conftest.smoke_check``): its runs and its output."""
    return smoke_check


@pytest.mark.slow
def test_smoke_check_passes_against_the_committed_reference(smoke_runs: tuple[Path, str]
                                                            ) -> None:
    _, stdout = smoke_runs
    committed = load_reference(COMMITTED)
    assert f"all {len(committed.metrics)} metrics within their bands" in stdout


@pytest.mark.slow
def test_a_moved_value_fails_and_is_printed(smoke_runs: tuple[Path, str], tmp_path: Path
                                            ) -> None:
    runs, _ = smoke_runs
    data = json.loads(COMMITTED.read_text())
    data["metrics"][HITS]["value"] += 5
    copy = tmp_path / "smoke.json"
    copy.write_text(json.dumps(data))
    done = _bench("--profile", "smoke", "--runs", str(runs), "--reference", str(copy))
    assert done.returncode == 1, done.stdout[-4000:] + done.stderr[-4000:]
    assert "15 already finished" in done.stdout
    (line,) = [line for line in done.stdout.splitlines() if line.startswith(f"| {HITS} |")]
    original = data["metrics"][HITS]["value"] - 5
    assert f"| {original + 5:g} | {original:g} |" in line


@pytest.mark.slow
def test_update_on_a_copy_appends_history_and_keeps_bands(smoke_runs: tuple[Path, str],
                                                          tmp_path: Path) -> None:
    runs, _ = smoke_runs
    data = json.loads(COMMITTED.read_text())
    data["metrics"][HITS]["value"] += 5
    data["metrics"][HITS]["band"] = 2.0
    data["metrics"][HITS]["reason"] = "widened by hand"
    copy = tmp_path / "smoke.json"
    copy.write_text(json.dumps(data))
    done = _bench("--profile", "smoke", "--runs", str(runs), "--reference", str(copy),
                  "--update", "--reason", "checking the update")
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-4000:]
    updated = load_reference(copy)
    assert len(updated.history) == len(data["history"]) + 1
    last = updated.history[-1]
    original = data["metrics"][HITS]["value"] - 5
    assert last.reason == "checking the update" and "--update" in last.command
    assert last.changed == {HITS: (original + 5, original)}
    assert updated.metrics[HITS] == MetricEntry(value=original, band=2.0,
                                                reason="widened by hand")
    assert set(updated.metrics) == set(data["metrics"])
