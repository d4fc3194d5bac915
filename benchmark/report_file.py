"""Atomic writes of the Markdown reports under ``reports/``.

Several commands share one report file (``bench perf env`` and ``bench perf algos`` both
write ``reports/perf.md``), each owning one section between HTML-comment markers, so that
re-running one command refreshes its own figures and leaves the others' alone. Every write
goes to a temporary file first and replaces the target in one step: a kill mid-write never
leaves a truncated report.
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path


def write_atomic(path: Path | str, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file in the same folder."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.")
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(text)
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return target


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
