"""What a benchmark ran on (CPU, GPU, Python, torch, kernel settings, installed packages),
for the reports that print its figures and the reference that pins its bits."""

from __future__ import annotations

import hashlib
import os
import platform
import re
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy
import torch as th

from benchmark.experiments.portable_kernels import kernel_settings

PROJECT = "tzsg3d"
"""The distribution name of this project, left out of the package set."""


def _cpuinfo(field: str) -> str | None:
    """The first ``field`` of ``/proc/cpuinfo``, None where there is none."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith(field):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo`` where there is one, else what Python knows)."""
    return _cpuinfo("model name") or platform.processor() or platform.machine()


def cpu_vendor() -> str:
    """The CPU's vendor as ``cpuid`` names it (``GenuineIntel``, ``AuthenticAMD``), else
    the machine type (``aarch64``, ...)."""
    return _cpuinfo("vendor_id") or platform.machine()


def _canonical(name: str) -> str:
    """A distribution name as PyPI compares them (PEP 503)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def installed_packages() -> dict[str, str]:
    """Every distribution installed beside this project, ``{name: version}``, sorted.

    Under ``make test`` this is exactly ``requirements/lock.txt``; results are pinned to
    the bit, so a reference records it and a check run elsewhere can say what differs.
    """
    found = {_canonical(dist.metadata["Name"]): dist.version
             for dist in metadata.distributions() if dist.metadata["Name"]}
    found.pop(_canonical(PROJECT), None)
    return dict(sorted(found.items()))


def packages_digest(packages: dict[str, str]) -> str:
    """sha256 of the ``name==version`` lines of a package set (a lock's identity)."""
    lines = "\n".join(f"{name}=={version}" for name, version in sorted(packages.items()))
    return hashlib.sha256(lines.encode()).hexdigest()


def package_differences(before: dict[str, str], after: dict[str, str]) -> list[str]:
    """``name old -> new`` for each package whose version differs (``-`` where absent)."""
    return [f"{name} {before.get(name, '-')} -> {after.get(name, '-')}"
            for name in sorted(set(before) | set(after)) if before.get(name) != after.get(name)]


def machine_description() -> dict[str, Any]:
    """What the runs ran on, for REPORT.md and perf.md."""


    kernels = {key: value for key, value in kernel_settings().items() if value is not None}
    return {
        "cpu": cpu_model(),
        **({"kernel_settings": kernels} if kernels else {}),  # only where a user set them
        "logical_cpus": os.cpu_count(),
        "gpu": th.cuda.get_device_name(0) if th.cuda.is_available() else None,
        "python": platform.python_version(),
        "torch": th.__version__,
        "numpy": numpy.__version__,
        "platform": platform.platform(),
    }
