"""Atomic writes and an inter-process lock, for every file the project produces.

A write goes to a temporary file in the target's folder and replaces the target in one
step (``os.replace``), so a kill mid-write leaves the old file or the new one, never half
of one. The result gets the permissions a plain ``open()`` would give it (0666 less the
umask) rather than ``mkstemp``'s private 0600: reports, checkpoints and recordings are
meant to be shared. Recordings (``envs.tacview``) and the runner's files (``benchmark``)
both write through here.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

from filelock import FileLock, Timeout

LOCK_TIMEOUT_S = 600.0
"""How long :func:`exclusive_lock` waits for another process before it gives up."""


def _shared_mode() -> int:
    """0666 less the process's umask: what ``open(path, "w")`` would create."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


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
        os.chmod(temporary, _shared_mode())
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return target


def write_atomic(path: Path | str, text: str) -> Path:
    """Write ``text`` (UTF-8, ``\\n`` line ends) to ``path`` atomically."""
    return write_file_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8",
                                                             newline="\n"))


@contextlib.contextmanager
def exclusive_lock(path: Path | str, timeout_s: float = LOCK_TIMEOUT_S) -> Iterator[None]:
    """Hold an exclusive lock on ``path`` (created if missing) for the duration, so that
    processes doing one-time set-up on a shared file take turns; waiting longer than
    ``timeout_s`` raises ``TimeoutError`` naming the file."""
    lock = FileLock(str(path), timeout=timeout_s)
    try:
        lock.acquire()
    except Timeout:
        raise TimeoutError(f"{path}: still locked by another process after {timeout_s:g} s; "
                           f"if no other process is running, delete the file") from None
    try:
        yield
    finally:
        lock.release()
