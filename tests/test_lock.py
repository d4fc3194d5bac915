"""``requirements/lock.txt``: it matches pyproject.toml, pins every package with hashes,
keeps torch's CPU build, and is the only source of versions for ``make test``."""

from __future__ import annotations

import importlib.util
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path
from types import ModuleType

import pytest

REPO = Path(__file__).resolve().parents[1]


def _lock_module() -> ModuleType:
    spec = importlib.util.spec_from_file_location("lock_script", REPO / "requirements" / "lock.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


lock = _lock_module()


def _names(requirements: list[str]) -> set[str]:
    return {re.sub(r"[-_.]+", "-", re.match(r"[A-Za-z0-9._-]+", r)[0]).lower()  # type: ignore[index]
            for r in requirements}


def test_the_committed_lock_matches_pyproject() -> None:
    assert lock.recorded_digest() == lock.inputs_digest()
    assert lock.problem((3, 11)) is None


def test_every_dependency_and_build_tool_is_pinned_with_hashes() -> None:
    text = lock.LOCK.read_text()
    pins = lock.pins(text)
    project = tomllib.loads(lock.PYPROJECT.read_text())
    wanted = _names(project["project"]["dependencies"])
    for requirements in project["project"]["optional-dependencies"].values():
        wanted |= _names([r for r in requirements if not r.startswith("tzsg3d")])
    wanted |= _names(project["build-system"]["requires"]) | {"pip"}
    assert wanted <= set(pins), sorted(wanted - set(pins))
    assert pins["torch"] == "2.13.0+cpu"
    assert not any(name.startswith("nvidia-") for name in pins)  # no CUDA build crept in
    blocks = re.split(r"\n(?=[a-z0-9])", text.split("\n", 4)[4])
    assert all("--hash=sha256:" in block for block in blocks if "==" in block)


def test_a_changed_dependency_makes_the_lock_stale(tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    copy = tmp_path / "pyproject.toml"
    copy.write_text(lock.PYPROJECT.read_text().replace('"numba>=0.59"', '"numba>=0.60"'))
    assert lock.inputs_digest(copy) != lock.inputs_digest()
    monkeypatch.setattr(lock, "PYPROJECT", copy)
    reason = lock.problem((3, 11))
    assert reason == ("requirements/lock.txt is stale: pyproject.toml's dependencies changed "
                      "since it was made; run `make lock`")
    # a change outside the dependencies (tool settings) leaves the lock valid
    copy.write_text((REPO / "pyproject.toml").read_text().replace("line-length = 100",
                                                                 "line-length = 99"))
    assert lock.problem((3, 11)) is None


def test_another_python_is_told_which_one_the_lock_is_for() -> None:
    reason = lock.problem((3, 12))
    assert reason is not None and "CPython 3.11" in reason and "PYTHON=python3.11" in reason


@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_make_refuses_a_stale_lock_in_one_line_before_installing(tmp_path: Path) -> None:
    for name in ("Makefile", "pyproject.toml"):
        shutil.copy(REPO / name, tmp_path / name)
    (tmp_path / "requirements").mkdir()
    shutil.copy(lock.LOCK, tmp_path / "requirements" / "lock.txt")
    shutil.copy(REPO / "requirements" / "lock.py", tmp_path / "requirements" / "lock.py")
    pyproject = tmp_path / "pyproject.toml"
    pyproject.write_text(pyproject.read_text().replace('"rich>=13"', '"rich>=14"'))
    done = subprocess.run(["make", "-s", "test", f"PYTHON={sys.executable}"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode != 0
    errors = [line for line in done.stderr.splitlines() if line.startswith("error:")]
    assert errors == ["error: requirements/lock.txt is stale: pyproject.toml's dependencies "
                      "changed since it was made; run `make lock`"]
    assert not (tmp_path / ".venv").exists()


def test_newer_lists_packages_away_from_their_pins(tmp_path: Path) -> None:
    pins = lock.pins(lock.LOCK.read_text())
    freeze = tmp_path / "freeze.txt"
    lines = [f"{name}=={version}" for name, version in pins.items() if name != "ray"]
    freeze.write_text("\n".join([*lines, "ray==99.0.0", "extra-package==1.0"]))
    assert lock.newer(freeze) == ["  extra-package - -> 1.0", f"  ray {pins['ray']} -> 99.0.0"]


def test_make_test_and_reproduce_take_versions_from_the_lock_only() -> None:
    """Every pip install outside `make lock` and `make test-latest` installs the lock (with
    hashes) or the project itself without its dependencies."""
    recipes: dict[str, list[str]] = {}
    target = None
    for line in (REPO / "Makefile").read_text().splitlines():
        if line and not line.startswith(("\t", "#", " ")) and ":" in line and "=" not in line:
            target = line.split(":", 1)[0]
        elif line.startswith("\t") and target is not None:
            recipes.setdefault(target, []).append(line.strip())
    installs = [(target, line) for target, lines in recipes.items()
                if target not in ("lock", "test-latest")
                for line in lines if "pip install" in line]
    assert installs, "the Makefile installs nothing?"
    for target, line in installs:
        assert ("--require-hashes -r $(LOCK)" in line
                or ("--no-deps" in line and line.endswith("-e ."))), (target, line)
    assert "$(STAMP)" in next(line for line in (REPO / "Makefile").read_text().splitlines()
                              if line.startswith("test:"))
    assert "make test" in (REPO / ".ci" / "run").read_text()
