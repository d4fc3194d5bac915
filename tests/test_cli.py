"""The `bench` dispatcher: every subcommand is reachable and lists its own options."""

from __future__ import annotations

import pytest

from benchmark import cli


@pytest.mark.parametrize("path", list(cli.COMMANDS))
def test_every_subcommand_help_lists_its_options(
    path: tuple[str, ...], capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        cli.main([*path, "--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert f"bench {' '.join(path)}" in out
    assert "--" in out.split("options:")[1].replace("--help", "")


def test_unknown_subcommand_is_an_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["fly-to-the-moon"])
    assert exit_info.value.code == 2
    assert "invalid choice" in capsys.readouterr().err
