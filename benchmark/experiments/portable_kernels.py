"""CPU kernel settings under which a seed gives the same bits on any x86-64 CPU with AVX2.

On one CPU model a seed fixes every bit of a run. Across models, two libraries under torch
pick their kernels by the CPU they find, and so change the last bits of the trained
networks, and through them every episode that follows:

- oneMKL, every matrix product. ``MKL_CBWR=COMPATIBLE`` selects its one SSE2 code path,
  the branch oneMKL supports on Intel and other CPUs alike.
- oneDNN, the LSTM. ``ONEDNN_MAX_CPU_ISA=AVX2`` caps it at AVX2.

Measured on the smoke profile's 75 stored results (episode logs, evaluations, network
weights per checkpoint) on an AVX-512 Xeon, 2026-12-12: without these settings,
``MKL_ENABLE_INSTRUCTIONS=AVX2`` (what an AVX2-only CPU would run) changed 30 of the 75
and ``ONEDNN_MAX_CPU_ISA=AVX2`` 6 (the recurrent runs' weights). With them, an emulated
AVX2-only CPU (``ATEN_CPU_CAPABILITY=avx2``, ``MKL_ENABLE_INSTRUCTIONS=AVX2``,
``NPY_DISABLE_CPU_FEATURES``, ``NUMBA_CPU_NAME=haswell``) gave identical results, as did a
second process, ``NUMBA_CPU_NAME=generic`` and ``OMP_NUM_THREADS=2``. Not covered: CPUs
without AVX2 (``ATEN_CPU_CAPABILITY=default`` changed 48 of the 75, from the initial
weights on), non-x86 CPUs, and other vendors: on an AMD EPYC (Zen 4, AVX-512, 2026-12-20)
the feed-forward runs still differ from the Xeon's, by the same bits under
``NUMBA_CPU_NAME=generic``, under ``ATEN_CPU_CAPABILITY=avx2`` with
``MKL_ENABLE_INSTRUCTIONS=AVX2`` and under ``OPENBLAS_CORETYPE=SkylakeX``, so ``bench check``
keeps a reference per CPU vendor (:func:`benchmark.regression.reference.default_reference`).

They cost speed, so ``bench`` leaves the libraries' defaults for training: 4000 decisions
(`bench train ALGO --profile quick --set timesteps=4000`) took 1.38x the wall time for
LSTM-DQN and 1.54x for DQN (gradient steps 2.1x) on that Xeon. ``bench check`` runs
under them, since its reference must hold on whatever CPU CI has; set them in the
environment to get the same portability from any command.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator

PORTABLE_KERNELS: dict[str, str] = {"MKL_CBWR": "COMPATIBLE", "ONEDNN_MAX_CPU_ISA": "AVX2"}


@contextlib.contextmanager
def portable_kernels() -> Iterator[None]:
    """:data:`PORTABLE_KERNELS` in ``os.environ`` for the duration, then the old values.

    Processes started inside (the run pool's spawned workers) load their libraries under
    them; a Ray worker gets them through its task's ``runtime_env``.
    """
    saved = kernel_settings()
    os.environ.update(PORTABLE_KERNELS)
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def kernel_settings() -> dict[str, str | None]:
    """The values in force now of the variables :data:`PORTABLE_KERNELS` names."""
    return {key: os.environ.get(key) for key in PORTABLE_KERNELS}
