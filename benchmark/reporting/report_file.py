"""The shared Markdown reports and their tables.

Several commands share one report file (``bench perf env`` and ``bench perf algos`` both
write ``reports/perf.md``), each owning one section between HTML-comment markers, so that
re-running one command refreshes its own figures and leaves the others' alone. Every write
goes through :func:`envs.files.write_atomic` (a temporary file replacing the target in one
step): a kill mid-write never leaves a truncated report.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from pathlib import Path

from envs.files import write_atomic


def markdown_table(header: Sequence[object], rows: Iterable[Sequence[object]]) -> list[str]:
    """The lines of a GitHub-flavoured Markdown table; cells are written with ``str``."""
    lines = ["| " + " | ".join(str(c) for c in header) + " |",
             "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def _markers(key: str) -> tuple[str, str]:
    return f"<!-- begin {key} -->", f"<!-- end {key} -->"


def marked_section(key: str, body: str) -> str:
    """``body`` between the markers of section ``key``, as :func:`update_section` finds it
    (for a report written whole that keeps one section refreshable on its own)."""
    begin, end = _markers(key)
    return f"{begin}\n{body.strip()}\n{end}"


def update_section(path: Path | str, key: str, body: str, title: str) -> Path:
    """Replace the section ``key`` of the report at ``path`` by ``body`` (append if absent).

    A missing file is created with ``title`` as its first heading. ``body`` is written
    between the markers ``<!-- begin KEY -->`` and ``<!-- end KEY -->``.
    """
    target = Path(path)
    begin, end = _markers(key)
    block = marked_section(key, body)
    text = target.read_text(encoding="utf-8") if target.is_file() else f"# {title}\n"
    pattern = re.compile(re.escape(begin) + r".*?" + re.escape(end), re.DOTALL)
    if pattern.search(text):
        text = pattern.sub(lambda _: block, text, count=1)
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    return write_atomic(target, text)
