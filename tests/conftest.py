"""Shared test set-up: one torch thread per worker so parallel test workers don't fight."""

from __future__ import annotations

import os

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
