"""Paper-scale runs split across machines: ``--shard K/N`` deals the planned runs into N
disjoint shards, and the report names the runs still missing."""

from __future__ import annotations

from pathlib import Path

import pytest

from benchmark.experiments.configs import ConfigError
from benchmark.experiments.planning import parse_shard, plan_runs, shard_of, unfinished_runs
from benchmark.experiments.runs import write_json_atomic
from benchmark.reporting.report import _missing_lines
from benchmark.reporting.results import load_results


def test_shards_partition_the_plan(tmp_path: Path) -> None:
    planned = plan_runs(["fig10", "fig11"], "paper", None, tmp_path, reading="paper")
    assert len(planned) == 75
    shards = [shard_of(planned, k, 4) for k in range(1, 5)]
    roots = [run.paths.root for shard in shards for run in shard]
    assert sorted(roots) == sorted(run.paths.root for run in planned)  # every run once
    assert max(map(len, shards)) - min(map(len, shards)) <= 1
    for shard in shards:  # each shard keeps the plan's order (longest first)
        order = [planned.index(run) for run in shard]
        assert order == sorted(order)


def test_a_shard_does_not_depend_on_what_is_finished(tmp_path: Path) -> None:
    before = [r.paths.root for r in shard_of(plan_runs(["fig11"], "quick", None, tmp_path,
                                                       reading="paper"), 2, 3)]
    done = plan_runs(["fig11"], "quick", None, tmp_path, reading="paper")[0].paths
    done.root.mkdir(parents=True)
    for marker in (done.train_done, done.eval_done):
        write_json_atomic(marker, {})
    after = [r.paths.root for r in shard_of(plan_runs(["fig11"], "quick", None, tmp_path,
                                                      reading="paper"), 2, 3)]
    assert before == after


@pytest.mark.parametrize("text", ["0/4", "5/4", "1", "a/b", "1/0"])
def test_bad_shards_are_named(text: str) -> None:
    with pytest.raises(ConfigError, match=rf"--shard '{text}': expected K/N"):
        parse_shard(text)
    assert parse_shard("3/8") == (3, 8)


def test_the_report_names_the_missing_runs(tmp_path: Path) -> None:
    planned = plan_runs(["fig11"], "quick", None, tmp_path, reading="paper")
    finished = planned[0].paths
    finished.root.mkdir(parents=True)
    for marker in (finished.train_done, finished.eval_done):
        write_json_atomic(marker, {})
    assert len(unfinished_runs(["fig11"], "quick", None, tmp_path, "paper")) == len(planned) - 1
    write_json_atomic(tmp_path / "manifest.json",
                      {"profile": "quick", "seeds": [0, 1, 2], "experiments": ["fig11"]})
    lines = _missing_lines(load_results(tmp_path), tmp_path, "paper")
    assert lines[0].startswith(f"Missing: {len(planned) - 1} run(s) of fig11 at profile quick")
    assert "fig11/dqn/fig9c/seed_0" in lines[0] or "fig11/dqn/fig9c/seed_1" in lines[0]
    # a second root (results committed from another machine) holds another finished run
    other = tmp_path / "committed"
    elsewhere = other.joinpath(*planned[1].paths.root.parts[-4:])
    elsewhere.mkdir(parents=True)
    for name in ("train_done.json", "eval_done.json"):
        write_json_atomic(elsewhere / name, {})
    lines = _missing_lines(load_results([tmp_path, other]), [tmp_path, other], "paper")
    assert lines[0].startswith(f"Missing: {len(planned) - 2} run(s) of fig11")
    assert "/".join(planned[1].paths.root.parts[-4:]) not in lines[0]


def test_bench_reproduce_refuses_a_bad_shard_before_training(tmp_path: Path,
                                                            capsys: pytest.CaptureFixture) -> None:
    from benchmark.cli import main

    code = main(["reproduce", "fig11", "--profile", "smoke", "--reading", "paper",
                 "--runs", str(tmp_path),
                 "--shard", "9/4", "--no-report"])
    assert code == 2
    assert "--shard '9/4': expected K/N" in capsys.readouterr().out
    assert not any(tmp_path.iterdir())
