"""Atomic writes: a failed write leaves the old file, the result is as shareable as a plain
``open()`` makes it, and the inter-process lock gives up with a message naming the file."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from envs.files import exclusive_lock, write_atomic, write_file_atomic


def test_a_failed_write_leaves_the_old_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    report = tmp_path / "report.md"
    write_atomic(report, "complete old report\n")

    def broken_replace(*_: object) -> None:
        raise OSError("disk full")

    monkeypatch.setattr("envs.files.os.replace", broken_replace)
    with pytest.raises(OSError):
        write_atomic(report, "half")
    assert report.read_text() == "complete old report\n"
    assert [p.name for p in tmp_path.iterdir()] == ["report.md"]  # no temporary left behind


@pytest.mark.parametrize("umask", [0o022, 0o077])
def test_written_files_get_the_mode_open_would_give_not_mkstemps(tmp_path: Path,
                                                                  umask: int) -> None:
    previous = os.umask(umask)
    try:
        text = write_atomic(tmp_path / "a.md", "x\n")
        binary = write_file_atomic(tmp_path / "b.zip", lambda tmp: tmp.write_bytes(b"z"))
        plain = tmp_path / "c.txt"
        plain.write_text("y")
    finally:
        os.umask(previous)
    expected = stat.S_IMODE(plain.stat().st_mode)
    assert expected == 0o666 & ~umask
    for path in (text, binary):
        assert stat.S_IMODE(path.stat().st_mode) == expected, path


def test_text_is_utf8_with_unix_line_ends(tmp_path: Path) -> None:
    path = write_atomic(tmp_path / "t.acmi", "FileType=text/acmi/tacview\nµ\n")
    assert path.read_bytes() == "FileType=text/acmi/tacview\nµ\n".encode()


def test_the_lock_gives_up_naming_the_file(tmp_path: Path) -> None:
    lock = tmp_path / "setup.lock"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from envs.files import exclusive_lock\n"
         f"with exclusive_lock({str(lock)!r}):\n    print('held', flush=True); time.sleep(30)"],
        stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        with (pytest.raises(TimeoutError, match=r"setup\.lock: still locked by another"),
              exclusive_lock(lock, timeout_s=0.2)):
            pass
    finally:
        holder.kill()
        holder.wait()
    with exclusive_lock(lock, timeout_s=5):  # free once its holder is gone
        pass
