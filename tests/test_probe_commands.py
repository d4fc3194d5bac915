"""`bench probe goals` and `bench probe head` refuse bad input with the reason, writing nothing."""

from __future__ import annotations

from typing import Any

import pytest

from benchmark.cli import main


@pytest.mark.parametrize(("probe", "message"), [
    ("goals", "no finished run on TZSG3D-Goal-v0 in ablations.none"),
    ("head", "no finished run in ablations.none"),
])
def test_the_command_names_a_missing_group(probe: str, message: str, tmp_path: Any,
                                           capsys: Any) -> None:
    out = tmp_path / "probe.md"
    code = main(["probe", probe, "--runs", str(tmp_path), "--groups", "ablations.none",
                 "--markdown", str(out)])
    assert code == 2 and not out.exists()
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("probe", ["goals", "head"])
def test_the_command_names_an_unknown_opponent(probe: str, tmp_path: Any, capsys: Any) -> None:
    out = tmp_path / "probe.md"
    code = main(["probe", probe, "--runs", str(tmp_path), "--groups", "ablations.none",
                 "--markdown", str(out), "--opponent", "ace"])
    assert code == 2 and not out.exists()
    assert "--opponent 'ace'; allowed: expert, pursuit" in capsys.readouterr().err
