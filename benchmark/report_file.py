"""Atomic writes of every file the harness produces, and the shared Markdown reports.

Several commands share one report file (``bench perf env`` and ``bench perf algos`` both
write ``reports/perf.md``), each owning one section between HTML-comment markers, so that
re-running one command refreshes its own figures and leaves the others' alone. Every write
goes to a temporary file first and replaces the target in one step: a kill mid-write never
leaves a truncated report. Run files (checkpoints, logs, evaluations, figures) go through
the same :func:`write_file_atomic`.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import tempfile
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path


def markdown_table(header: Sequence[object], rows: Iterable[Sequence[object]]) -> list[str]:
    """The lines of a GitHub-flavoured Markdown table; cells are written with ``str``."""
    lines = ["| " + " | ".join(str(c) for c in header) + " |",
             "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


@contextlib.contextmanager
def exclusive_lock(path: Path | str) -> Iterator[None]:
    """Hold an exclusive ``flock`` on ``path`` (created if missing) for the duration, so that
    processes doing one-time set-up on a shared file take turns."""
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def write_file_atomic(path: Path | str, write: Callable[[Path], object]) -> Path:
    """Call ``write(temporary_path)`` and move the result onto ``path`` in one step.

    The temporary file sits in the target's folder (so the rename is atomic) and keeps
    its suffix, for writers that pick a format from it (``model.save``, ``savefig``).
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.",
                                         suffix=target.suffix)
    os.close(handle)
    try:
        write(Path(temporary))
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return target


def write_atomic(path: Path | str, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file in the same folder."""
    return write_file_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def _markers(key: str) -> tuple[str, str]:
    return f"<!-- begin {key} -->", f"<!-- end {key} -->"


def update_section(path: Path | str, key: str, body: str, title: str) -> Path:
    """Replace the section ``key`` of the report at ``path`` by ``body`` (append if absent).

    A missing file is created with ``title`` as its first heading. ``body`` is written
    between the markers ``<!-- begin KEY -->`` and ``<!-- end KEY -->``.
    """
    target = Path(path)
    begin, end = _markers(key)
    block = f"{begin}\n{body.strip()}\n{end}"
    text = target.read_text(encoding="utf-8") if target.is_file() else f"# {title}\n"
    pattern = re.compile(re.escape(begin) + r".*?" + re.escape(end), re.DOTALL)
    if pattern.search(text):
        text = pattern.sub(lambda _: block, text, count=1)
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    return write_atomic(target, text)
