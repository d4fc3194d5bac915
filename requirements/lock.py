"""Make and check ``requirements/lock.txt``, the exact environment of ``make test``.

``python3 requirements/lock.py compile --uv PATH`` resolves ``.[dev]`` (and the build
requirements, pip included) with ``uv pip compile`` into exact versions and hashes for the
lock's target (CPython 3.11, Linux x86-64, torch's CPU build), and writes the digest of the
inputs it was made from into the lock's first line. ``python3 requirements/lock.py check``
(run by every Makefile target before it installs anything) recomputes that digest from
``pyproject.toml`` and exits 1 with a one-line message when the lock is stale or the
interpreter is not the lock's target, so a stale lock never leaves a half-installed venv.

Stdlib only: it runs with the system Python before any venv exists.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = ROOT / "pyproject.toml"
LOCK = ROOT / "requirements" / "lock.txt"
TARGET_PYTHON = (3, 11)
TARGET_PLATFORM = "x86_64-manylinux_2_28"
TORCH = "torch==2.13.0+cpu"
"""The CPU build of torch: pip finds it in the machine's wheel folder (``--find-links``)
or, elsewhere, on https://download.pytorch.org/whl/cpu; a plain ``torch`` pin would
resolve to PyPI's CUDA build (several GB)."""
EXTRAS = ("dev",)
BUILD_TOOLS = ("pip",)
"""Installed from the lock too, so that the venv holds nothing the lock does not name."""
DIGEST_PREFIX = "# inputs-sha256: "


def inputs_digest(pyproject: Path | None = None) -> str:
    """sha256 of everything the lock is resolved from (dependencies, extras, build
    requirements, Python and platform target, the torch pin)."""
    project = tomllib.loads((pyproject or PYPROJECT).read_text())
    inputs = {
        "requires-python": project["project"].get("requires-python"),
        "dependencies": project["project"].get("dependencies", []),
        "optional-dependencies": project["project"].get("optional-dependencies", {}),
        "build-system": project.get("build-system", {}).get("requires", []),
        "build-tools": list(BUILD_TOOLS),
        "extras": list(EXTRAS),
        "python": list(TARGET_PYTHON),
        "platform": TARGET_PLATFORM,
        "torch": TORCH,
    }
    return hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()


def recorded_digest(lock: Path | None = None) -> str | None:
    """The inputs digest written into the lock's first line, or None."""
    lock = lock or LOCK
    if not lock.exists():
        return None
    first = lock.read_text().split("\n", 1)[0]
    return first[len(DIGEST_PREFIX):].strip() if first.startswith(DIGEST_PREFIX) else None


def problem(python: tuple[int, int] | None = None) -> str | None:
    """Why the lock cannot be installed by this interpreter as it stands, in one line."""
    python = python or (sys.version_info.major, sys.version_info.minor)
    if python != TARGET_PYTHON:
        wanted = ".".join(map(str, TARGET_PYTHON))
        return (f"{LOCK.relative_to(ROOT)} is for CPython {wanted}, this is "
                f"{'.'.join(map(str, python))}: run make with PYTHON=python{wanted}")
    recorded = recorded_digest()
    if recorded is None:
        return f"{LOCK.relative_to(ROOT)} is missing or has no inputs digest: run `make lock`"
    if recorded != inputs_digest():
        return (f"{LOCK.relative_to(ROOT)} is stale: pyproject.toml's dependencies changed "
                f"since it was made; run `make lock`")
    return None


def pins(text: str) -> dict[str, str]:
    """``{name: version}`` of every ``name==version`` line (a lock or ``pip freeze``)."""
    found = {}
    for line in text.splitlines():
        match = re.match(r"^([A-Za-z0-9][A-Za-z0-9._-]*)(?:\[[^\]]*\])?==([^\s;\\]+)", line)
        if match:
            found[re.sub(r"[-_.]+", "-", match[1]).lower()] = match[2]
    return found


def newer(freeze: Path) -> list[str]:
    """``name locked -> installed`` for each package of ``freeze`` not at its locked version."""
    locked, installed = pins(LOCK.read_text()), pins(freeze.read_text())
    return [f"  {name} {locked.get(name, '-')} -> {installed.get(name, '-')}"
            for name in sorted(set(locked) | set(installed))
            if locked.get(name) != installed.get(name)]


def compile_lock(uv: str, find_links: str) -> None:
    """Resolve the newest versions allowed by pyproject.toml into the lock."""
    project = tomllib.loads(PYPROJECT.read_text())
    build = project.get("build-system", {}).get("requires", [])
    with tempfile.TemporaryDirectory() as scratch:
        extra = Path(scratch) / "build.in"
        extra.write_text("\n".join([*build, *BUILD_TOOLS, ""]))
        constraints = Path(scratch) / "torch.txt"
        constraints.write_text(TORCH + "\n")
        output = Path(scratch) / "lock.txt"
        command = [uv, "pip", "compile", PYPROJECT.name, str(extra),
                   *[flag for name in EXTRAS for flag in ("--extra", name)],
                   "--constraint", str(constraints), "--find-links", find_links,
                   "--python-version", ".".join(map(str, TARGET_PYTHON)),
                   "--python-platform", TARGET_PLATFORM, "--generate-hashes",
                   "--quiet", "--no-header",
                   "--output-file", str(output)]
        subprocess.run(command, check=True, cwd=ROOT)
        body = output.read_text().replace(scratch, "<lock inputs>")
    header = [
        f"{DIGEST_PREFIX}{inputs_digest()}",
        "# The exact environment of `make test` and `make reproduce`: every package of",
        "# `.[dev]`, its dependencies and the build tools, for CPython "
        f"{'.'.join(map(str, TARGET_PYTHON))} on Linux x86-64.",
        "# Made by `make lock` (uv pip compile); do not edit by hand.",
    ]
    tmp = LOCK.with_suffix(".tmp")
    tmp.write_text("\n".join(header) + "\n" + body)
    tmp.replace(LOCK)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("check", help="exit 1 with a one-line reason if the lock cannot be used")
    make = sub.add_parser("compile", help="resolve pyproject.toml into the lock")
    make.add_argument("--uv", required=True, help="the uv executable")
    make.add_argument("--find-links", required=True,
                      help="where torch's CPU wheel is (a folder or an HTML page)")
    sub.add_parser("digest", help="print the inputs digest of pyproject.toml")
    compare = sub.add_parser("newer", help="list the packages of a pip freeze file that "
                                           "differ from the lock")
    compare.add_argument("freeze", type=Path)
    args = parser.parse_args(argv)
    if args.command == "newer":
        print("\n".join(newer(args.freeze)) or "  (none)")
        return 0
    if args.command == "digest":
        print(inputs_digest())
        return 0
    if args.command == "compile":
        compile_lock(args.uv, args.find_links)
        return 0
    reason = problem()
    if reason is not None:
        print(f"error: {reason}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
