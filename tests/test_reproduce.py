"""``bench reproduce`` end to end: the smoke profile writes every output, and a run killed
mid-way resumes to the same results as an unbroken one."""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from benchmark.experiments.configs import ConfigError
from benchmark.experiments.planning import plan_runs
from benchmark.experiments.portable_kernels import PORTABLE_KERNELS
from benchmark.experiments.runs import RunPaths

pytestmark = [pytest.mark.xdist_group("smoke"), pytest.mark.slow]

FIGURES = ["fig10a", "fig10b", "fig11a", "fig11b", "fig11c", "fig11d", "fig11e",
           "fig11_overlay", "fig12a", "fig12b"]
TABLES = ["win_rates", "convergence", "probability_of_improvement"]


def _bench(*args: str) -> list[str]:
    return [sys.executable, "-m", "benchmark.cli", *args]


def _results(runs_root: Path, experiment: str) -> dict[str, object]:
    """Every stored result of an experiment that must not depend on timing or interruption."""
    out: dict[str, object] = {}
    for config in sorted((runs_root / experiment).glob("*/*/seed_*/config.json")):
        paths = RunPaths(config.parent)
        key = str(paths.root.relative_to(runs_root))
        out[key + "/episodes"] = pd.read_csv(paths.episodes_csv).to_dict("list")
        out[key + "/eval"] = paths.evaluations()
        out[key + "/checkpoints"] = [step for step, _ in paths.checkpoints()]
    return out


# The smoke check's runs were made under the portable kernel settings; runs made here to be
# compared with them bit for bit use the same settings.
PORTABLE_ENV = {**os.environ, **PORTABLE_KERNELS}


@pytest.fixture(scope="module")
def smoke(smoke_check: tuple[Path, str], tmp_path_factory: pytest.TempPathFactory
          ) -> tuple[Path, Path, str]:
    """``bench reproduce fig10 fig11 fig12 --profile smoke`` on a copy of the smoke check's
    runs: the runs are finished, so this adds Fig. 12 and the report."""
    root = tmp_path_factory.mktemp("smoke")
    runs, out = root / "runs", root / "reports"
    shutil.copytree(smoke_check[0], runs)
    done = subprocess.run(
        _bench("reproduce", "fig10", "fig11", "fig12", "--profile", "smoke", "--reading", "paper",
               "--jobs", "2",
               "--runs", str(runs), "--out", str(out)),
        capture_output=True, text=True, timeout=900, env=PORTABLE_ENV)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert "15 runs (15 already finished)" in done.stdout
    return runs, out, done.stdout


def test_smoke_reproduce_writes_every_output(smoke: tuple[Path, Path, str]) -> None:
    runs, out, stdout = smoke
    for name in FIGURES:
        assert (out / "figures" / f"{name}.png").stat().st_size > 10_000, name
    for name in ("fig12a", "fig12b"):
        assert (out / "acmi" / f"{name}.acmi").read_text().startswith("FileType=text/acmi")
    for name in TABLES:
        assert (out / "tables" / f"{name}.csv").is_file()
        assert (out / "tables" / f"{name}.md").read_text().count("|") > 10
    report = (out / "REPORT.md").read_text()
    assert "bench reproduce fig10 fig11 fig12 --profile smoke" in report
    assert "LSTM-DQN-HER" in report and ("| yes |" in report or "| no |" in report)
    perf = subprocess.run(_bench("perf", "reproduce", "--runs", str(runs), "--markdown",
                                 str(out / "perf.md")), capture_output=True, text=True)
    assert perf.returncode == 0, perf.stderr[-2000:]
    section = (out / "perf.md").read_text()
    assert "bench reproduce --profile smoke" in section and "gradient updates" in section
    assert "Projected `paper` profile" in section
    perf = subprocess.run(_bench("perf", "reproduce", "--runs", str(runs), "--groups", "fig11",
                                 "--markdown", str(out / "perf.md")),
                          capture_output=True, text=True)
    assert perf.returncode == 0, perf.stderr[-2000:]
    sections = (out / "perf.md").read_text()
    assert "## `bench reproduce --profile smoke`" in sections  # the whole profile's stays
    fig11 = sections.split("## `bench reproduce --profile smoke --groups fig11`")[1]
    assert "the 5 finished runs of fig11" in fig11.split("<!-- end")[0]
    manifest = json.loads((runs / "manifest.json").read_text())
    assert manifest["profile"] == "smoke" and manifest["seeds"] == [0]
    assert manifest["experiments"] == ["fig10", "fig11", "fig12"]
    # the smoke check trained all 15 runs (5 algorithms x 9a, 9b, 9c; fig12 reuses fig10's)
    assert manifest["invocations"][-1]["runs_finished"] == 0
    assert stdout.count("done fig1") == 0
    # each fig11 run: a checkpoint every 1000 steps, each played against all five experts
    for paths in (RunPaths(p.parent) for p in (runs / "fig11").glob("*/*/seed_0/config.json")):
        evaluations = paths.evaluations()
        assert [e["timesteps"] for e in evaluations] == [1000, 2000]
        assert all(len(e["opponents"]) == 5 and e["rounds"] == 100 for e in evaluations)


def test_rerun_skips_finished_runs(smoke: tuple[Path, Path, str]) -> None:
    runs, out, _ = smoke
    stamps = {p: p.stat().st_mtime_ns for p in runs.glob("*/*/*/seed_*/eval/*.json")}
    done = subprocess.run(
        _bench("reproduce", "fig11", "--profile", "smoke", "--reading", "paper", "--runs",
               str(runs), "--out",
               str(out), "--no-report"), capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "5 runs (5 already finished)" in done.stdout
    assert stamps == {p: p.stat().st_mtime_ns for p in stamps}


def test_killed_reproduce_resumes_to_the_same_results(
    smoke: tuple[Path, Path, str], tmp_path: Path
) -> None:
    runs = tmp_path / "runs"
    command = _bench("reproduce", "fig11", "--profile", "smoke", "--reading", "paper",
                     "--jobs", "2", "--runs",
                     str(runs), "--no-report")
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True, env=PORTABLE_ENV)
    deadline = time.monotonic() + 300
    try:
        # kill once one run has finished and another is part-way through training
        while time.monotonic() < deadline:
            finished = list(runs.glob("fig11/*/*/seed_0/eval_done.json"))
            partial = [p for p in runs.glob("fig11/*/*/seed_0/checkpoints/*.zip")
                       if not (p.parent.parent / "train_done.json").is_file()]
            if finished and partial:
                break
            assert process.poll() is None, "reproduce ended before it could be killed"
            time.sleep(0.05)
        else:
            pytest.fail("no moment with a finished run and a run in flight")
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=30)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    kept = {p: p.stat().st_mtime_ns for p in finished[0].parent.glob("eval/*.json")}
    done = subprocess.run(command, capture_output=True, text=True, timeout=600,
                          env=PORTABLE_ENV)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert kept == {p: p.stat().st_mtime_ns for p in kept}  # the finished run was not redone
    assert _results(runs, "fig11") == _results(smoke[0], "fig11")


def test_sigterm_stops_reproduce_with_its_finished_runs_recorded(tmp_path: Path) -> None:
    """The manifest lists each run as it finishes; SIGTERM to ``bench reproduce`` alone marks
    the invocation interrupted and stops the workers of the runs in flight."""
    runs = tmp_path / "runs"
    process = subprocess.Popen(
        _bench("reproduce", "fig11", "--profile", "smoke", "--reading", "paper", "--jobs", "2",
               "--runs", str(runs), "--no-report", "--set", "timesteps=600",
               "--set", "evaluation.rounds=4"),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    manifest_path = runs / "manifest.json"
    deadline = time.monotonic() + 300
    try:
        while time.monotonic() < deadline:
            if manifest_path.is_file():
                break
            assert process.poll() is None, "reproduce ended before it could be stopped"
            time.sleep(0.05)
        else:
            pytest.fail("no run finished in time")
        running = json.loads(manifest_path.read_text())
        process.send_signal(signal.SIGTERM)
        stdout, _ = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert running["invocations"][-1]["status"] == "running"
    assert len(running["runs"]) == running["invocations"][-1]["runs_finished"] >= 1
    assert process.returncode == 130, stdout[-2000:]
    assert "interrupted" in stdout
    manifest = json.loads(manifest_path.read_text())
    assert manifest["invocations"][-1]["status"] == "interrupted"
    assert set(running["runs"]) <= set(manifest["runs"])
    for label in manifest["runs"]:
        assert (Path(manifest["runs"][label]["root"]) / "eval_done.json").is_file(), label
    # Two runs were in flight, one of them just started: at most one can have finished since
    # (between its worker's last write and the stop); waiting for them would finish both.
    trained = list(runs.glob("fig11/*/*/seed_0/train_done.json"))
    assert len(trained) <= len(manifest["runs"]) + 1
    deadline = time.monotonic() + 30  # no worker is left training on its own
    while time.monotonic() < deadline:
        try:
            os.killpg(process.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        pytest.fail("processes of the stopped reproduce are still running")


def test_stored_run_with_another_config_is_refused(smoke: tuple[Path, Path, str]) -> None:
    with pytest.raises(ConfigError, match=r"different config \(differs in: .*hyperparams"):
        plan_runs(["fig11"], "smoke", [0], smoke[0], {"learning_rate": 0.5}, reading="paper")


def test_a_flipped_game_rule_trains_beside_the_old_runs_and_the_report_never_mixes(
        smoke: tuple[Path, Path, str], tmp_path: Path) -> None:
    """`--set scenario.weapon_zone.active=literal` and the same flip in a copied config
    directory are one new set of runs beside the shipped ones; the report's tables are
    unchanged by them."""
    runs, out, _ = smoke
    mine = tmp_path / "runs"
    shutil.copytree(runs, mine)
    small = ["--set", "timesteps=600", "--set", "evaluation.rounds=4", "--no-report"]
    flip = ["--set", "scenario.weapon_zone.active=literal"]
    done = subprocess.run(_bench("reproduce", "fig11", "--profile", "smoke", "--reading", "paper",
                                 "--runs",
                                 str(mine), *small, *flip),
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert "5 runs (0 already finished)" in done.stdout
    labels = sorted(p.name for p in (mine / "fig11" / "dqn").iterdir())
    assert labels[0] == "fig9c" and re.fullmatch(r"fig9c-[0-9a-f]{8}", labels[1])
    assert len(labels) == 2
    stored = json.loads((mine / "fig11" / "dqn" / labels[1] / "seed_0" / "config.json")
                        .read_text())
    assert stored["game"]["scenario"]["weapon_zone"]["active"] == "literal"

    configs = tmp_path / "configs"
    shutil.copytree(Path(__file__).resolve().parents[1] / "paper_configs", configs)
    rules = configs / "scenarios" / "_game_rules.yaml"
    rules.write_text(rules.read_text().replace("active: calibrated", "active: literal", 1))
    done = subprocess.run(_bench("reproduce", "fig11", "--profile", "smoke", "--reading", "paper",
                                 "--runs",
                                 str(mine), *small),
                          capture_output=True, text=True, timeout=600,
                          env={**os.environ, "TZSG3D_CONFIG_DIR": str(configs)})
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert "5 runs (5 already finished)" in done.stdout  # the same game as the --set flip

    report = tmp_path / "report"
    done = subprocess.run(_bench("report", "--runs", str(mine), "--out", str(report)),
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    # The flipped runs are rows of their own, labelled by their game; every number of the
    # shipped rules' rows is the same as without them.
    wins = pd.read_csv(report / "tables" / "win_rates.csv")
    assert set(wins.loc[wins["experiment"] == "fig11", "scenario"]) == {"fig9c", labels[1]}
    for table in ("win_rates.csv", "convergence.csv", "probability_of_improvement.csv"):
        mixed = pd.read_csv(report / "tables" / table)
        shipped = mixed[~mixed.isin([labels[1]]).any(axis=1)].reset_index(drop=True)
        pd.testing.assert_frame_equal(shipped, pd.read_csv(out / "tables" / table))
    def claims(path: Path) -> str:
        return path.read_text().split("## The paper's claims beside ours")[1].split("\n## ")[0]

    assert claims(report / "REPORT.md") == claims(out / "REPORT.md")
