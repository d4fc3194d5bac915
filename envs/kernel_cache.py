"""Keeps numba's on-disk cache honest about kernels that call kernels in other files.

Numba stamps a cached kernel with the modification time of the one file that defines it. A
kernel that calls (or inlines) kernels from other files keeps their old machine code after
those files change: the dynamics could be edited and the game would still fly the old
equations. :func:`refresh_stale_caches` fingerprints the contents of every source a group of
kernels depends on and empties the group's cache when the fingerprint changes, so the next
call recompiles them from the current sources.
"""

from __future__ import annotations

import hashlib
import inspect
from collections.abc import Iterable
from pathlib import Path
from types import ModuleType

from numba.core.dispatcher import Dispatcher


def sources_fingerprint(modules: Iterable[ModuleType]) -> str:
    """SHA-256 over the names and contents of the modules' source files."""
    digest = hashlib.sha256()
    for module in sorted(modules, key=lambda m: m.__name__):
        digest.update(module.__name__.encode())
        digest.update(Path(inspect.getfile(module)).read_bytes())
    return digest.hexdigest()


def cached_kernels(modules: Iterable[ModuleType]) -> list[Dispatcher]:
    """The ``cache=True`` numba kernels defined in ``modules``."""
    kernels = []
    for module in modules:
        for value in vars(module).values():
            if (
                isinstance(value, Dispatcher)
                and value.py_func.__module__ == module.__name__
                and getattr(value, "_cache", None) is not None
                and value.stats.cache_path
            ):
                kernels.append(value)
    return kernels


def refresh_stale_caches(
    tag: str, kernel_modules: Iterable[ModuleType], source_modules: Iterable[ModuleType]
) -> bool:
    """Empty the cache of ``kernel_modules``' kernels if ``source_modules`` changed.

    The fingerprint is kept beside numba's cache files as ``<tag>.sources``. Returns True when
    the caches were emptied. An unwritable cache directory just means numba recompiles.
    """
    kernels = cached_kernels(kernel_modules)
    if not kernels:
        return False
    fingerprint = sources_fingerprint(source_modules)
    stamp = Path(kernels[0].stats.cache_path) / f"{tag}.sources"
    try:
        if stamp.is_file() and stamp.read_text() == fingerprint:
            return False
    except OSError:
        pass
    for kernel in kernels:
        try:
            kernel._cache.flush()
        except OSError:
            continue
    try:
        stamp.parent.mkdir(parents=True, exist_ok=True)
        stamp.write_text(fingerprint)
    except OSError:
        pass
    return True
