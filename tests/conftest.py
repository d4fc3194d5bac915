"""Shared test set-up: one torch thread per worker so parallel test workers don't fight,
a real PostgreSQL server, and the suite's one smoke pipeline."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import torch  # noqa: E402

torch.set_num_threads(1)


from collections.abc import Iterator  # noqa: E402

import pytest  # noqa: E402
from postgres_server import (  # noqa: E402
    PostgresSetupError,
    PostgresUnavailable,
    running_postgres_url,
)

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def postgres_url() -> Iterator[str]:
    """A real PostgreSQL server's SQLAlchemy URL, one server per test worker.

    Skips only where no server can be had; a failed install or start-up fails the tests.
    """
    try:
        with running_postgres_url() as url:
            yield url
    except PostgresUnavailable as reason:
        pytest.skip(f"PostgreSQL unavailable: {reason}")
    except PostgresSetupError as error:
        pytest.fail(f"PostgreSQL set-up failed: {error}", pytrace=False)


@pytest.fixture(scope="session")
def smoke_check(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """The suite's one smoke pipeline: ``bench check --profile smoke`` against the committed
    reference, under the portable kernel settings. Its runs (Figs. 10 and 11, seed 0) are
    what the reproduce tests then build Fig. 12 and the report from, so ``make test``
    trains the smoke experiment once. Tests using it share the ``smoke`` xdist group."""
    runs = tmp_path_factory.mktemp("smoke") / "runs"
    done = subprocess.run([sys.executable, "-m", "benchmark.cli", "check", "--profile", "smoke",
                           "--runs", str(runs)], cwd=REPO, capture_output=True, text=True,
                          timeout=1200)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-4000:]
    return runs, done.stdout
