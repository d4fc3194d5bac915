"""Numba's cache must not keep a kernel's old callees after their file changes."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

CALLEE = """
import numba

@numba.njit(cache=True)
def offset(x):
    return x + {offset}
"""

CALLER = """
import sys
import numba
import callee
from callee import offset
from envs.kernel_cache import refresh_stale_caches

@numba.njit(cache=True)
def scaled(x):
    return offset(x) * 10

refresh_stale_caches("caller", [sys.modules[__name__]], [sys.modules[__name__], callee])
"""


def run_caller(folder: Path) -> str:
    command = [sys.executable, "-c", "import caller; print(caller.scaled(1))"]
    env = {**os.environ, "NUMBA_CACHE_DIR": str(folder / "numba_cache")}
    done = subprocess.run(command, cwd=folder, env=env, capture_output=True, text=True, check=True)
    return done.stdout.strip()


def test_editing_a_callee_recompiles_the_caller(tmp_path: Path) -> None:
    (tmp_path / "caller.py").write_text(CALLER)
    (tmp_path / "callee.py").write_text(CALLEE.format(offset=1))
    assert run_caller(tmp_path) == "20"
    assert any(tmp_path.glob("numba_cache/**/caller.scaled-*.nbi"))  # it really was cached
    (tmp_path / "callee.py").write_text(CALLEE.format(offset=2))
    assert run_caller(tmp_path) == "30"
