"""``<runs>/manifest.json`` as ``bench reproduce`` keeps it: one entry per invocation, kept
current while it runs, and every invocation of the root listed."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from benchmark.experiments.execution import ManifestRecorder


def _args(command: str) -> argparse.Namespace:
    return argparse.Namespace(command_line=command, profile="smoke", experiments=["fig11"],
                              jobs=2, executor="local", address=None)


def _result(label: str) -> dict[str, object]:
    return {"label": label, "train_wall_s": 1.0, "eval_wall_s": 2.0, "timesteps": 2000,
            "root": f"runs/{label}"}


def test_an_invocation_is_one_entry_kept_current_until_it_ends(tmp_path: Path) -> None:
    record = ManifestRecorder(tmp_path, _args("bench reproduce fig11"), [0], "t0")
    record([_result("a")], [])
    record([_result("a"), _result("b")], ["c"])
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert [i["status"] for i in manifest["invocations"]] == ["running"]
    assert manifest["invocations"][0]["runs_finished"] == 2
    assert manifest["invocations"][0]["runs_failed"] == ["c"]
    assert set(manifest["runs"]) == {"a", "b"}
    assert (record.results, record.failed) == ([_result("a"), _result("b")], ["c"])

    record(record.results, record.failed, status="interrupted")
    later = ManifestRecorder(tmp_path, _args("bench reproduce fig11"), [1], "t1")
    later([_result("d")], [], status="finished")
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert [(i["started_utc"], i["status"]) for i in manifest["invocations"]] == [
        ("t0", "interrupted"), ("t1", "finished")]
    assert set(manifest["runs"]) == {"a", "b", "d"} and manifest["seeds"] == [0, 1]
    assert manifest["started_utc"] == "t0"
