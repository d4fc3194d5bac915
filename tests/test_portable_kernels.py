"""The portable kernel settings are set for a block (bench check's runs) and then restored."""

from __future__ import annotations

import os

import pytest

from benchmark.experiments.portable_kernels import (
    PORTABLE_KERNELS,
    kernel_settings,
    portable_kernels,
)


def test_set_for_the_block_and_restored_after(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MKL_CBWR", "AUTO")
    monkeypatch.delenv("ONEDNN_MAX_CPU_ISA", raising=False)
    with portable_kernels():
        assert kernel_settings() == PORTABLE_KERNELS
    assert kernel_settings() == {"MKL_CBWR": "AUTO", "ONEDNN_MAX_CPU_ISA": None}
    with pytest.raises(RuntimeError), portable_kernels():
        raise RuntimeError
    assert os.environ["MKL_CBWR"] == "AUTO" and "ONEDNN_MAX_CPU_ISA" not in os.environ
