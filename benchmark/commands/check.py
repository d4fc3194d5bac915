"""``bench check``: re-run the smoke experiment and compare its metrics with the reference."""

from __future__ import annotations

import argparse
import shlex
import sys
import tempfile
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from rich.console import Console

from benchmark.commands.console import print_error
from benchmark.experiments.configs import ConfigError, load_profile
from benchmark.experiments.machine import cpu_model, installed_packages, machine_description
from benchmark.experiments.portable_kernels import PORTABLE_KERNELS
from benchmark.regression.reference import (
    CheckError,
    Reference,
    compare,
    default_reference,
    execute_experiments,
    load_reference,
    measure,
    moved_table,
    packages_note,
    save_reference,
    updated_reference,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--profile", default="smoke",
                        help="budget profile of paper_configs/profiles.yaml (default smoke)")
    parser.add_argument("--runs", type=Path, default=None,
                        help="keep the runs here and reuse finished ones (default: a "
                             "temporary folder, removed afterwards)")
    parser.add_argument("--jobs", type=int, default=2, help="runs in parallel (default 2)")
    parser.add_argument("--reference", type=Path, default=None,
                        help="reference file (default reports/reference/"
                             "<profile>.<CPU vendor>.json where this CPU's vendor has one, "
                             "else <profile>.json)")
    parser.add_argument("--update", action="store_true",
                        help="write the measured values into the reference, keeping its "
                             "bands and reasons and appending to its history")
    parser.add_argument("--reason", default=None,
                        help="why the reference changes (required with --update)")


def _usage_problem(args: argparse.Namespace) -> str | None:
    if args.jobs < 1:
        return f"--jobs must be at least 1, got {args.jobs}"
    if args.update and not (args.reason and args.reason.strip()):
        return "--update needs --reason TEXT saying why the reference changes"
    if args.reason is not None and not args.update:
        return "--reason is only used with --update"
    return None


def run(args: argparse.Namespace) -> int:
    console = Console(highlight=False, soft_wrap=True)  # whole lines, greppable in CI logs
    problem = _usage_problem(args)
    reference_path = args.reference or default_reference(args.profile)
    try:
        if problem is not None:
            raise CheckError(problem)
        load_profile(args.profile)
        reference = (load_reference(reference_path)
                     if not args.update or reference_path.exists() else None)
        if reference is not None and reference.profile != args.profile:
            raise CheckError(f"{reference_path}: field 'profile' is {reference.profile!r}, "
                             f"but --profile is {args.profile!r}")
        if args.runs is not None:
            measured, failed = _measure_in(args.runs, args.profile, args.jobs, console)
        else:
            with tempfile.TemporaryDirectory(prefix="bench-check-") as folder:
                measured, failed = _measure_in(Path(folder), args.profile, args.jobs, console)
    except (CheckError, ConfigError) as error:
        print_error(console, error)
        return 2
    if failed:
        console.print(f"[red]{len(failed)} run(s) failed:[/red] {', '.join(failed)}")
    if args.update:
        if failed:
            console.print("[red]reference not updated:[/red] every run must finish")
            return 1

        updated = updated_reference(
            reference, measured, profile=args.profile, reason=args.reason.strip(),
            command=shlex.join(["bench", *sys.argv[1:]]), machine=machine_description(),
            now=datetime.now(UTC).isoformat(timespec="seconds"),
            packages=installed_packages())
        save_reference(reference_path, updated)
        console.print(f"bench check: {reference_path} updated, {len(measured)} metrics, "
                      f"{len(updated.history[-1].changed)} changed")
        return 0
    assert reference is not None

    if reference.environment != PORTABLE_KERNELS:
        console.print(f"[yellow]note:[/yellow] {reference_path} was measured under "
                      f"{reference.environment}, these runs under {PORTABLE_KERNELS}")
    other_packages = packages_note(reference, installed_packages())
    if other_packages:
        console.print(f"[yellow]note:[/yellow] {reference_path}: {other_packages}")
    moved = compare(reference, measured)
    if moved:
        console.print(f"bench check: {len(moved)} of {len(set(reference.metrics) | set(measured))}"
                      f" metrics moved against {reference_path}:")
        print(moved_table(moved), flush=True)
        _explain_machine(reference, console)
        if other_packages:
            console.print("note: the installed packages differ from the reference's (above); "
                          "`make test` installs requirements/lock.txt exactly")
        return 1
    console.print(f"bench check: all {len(measured)} metrics within their bands of "
                  f"{reference_path} (profile {args.profile})")
    if other_packages:
        console.print("note: the metrics agree under other packages; after a lock refresh "
                      "record them with bench check --update --reason 'lock refresh'")
    return 0


def _measure_in(runs_root: Path, profile: str, jobs: int, console: Any
                ) -> tuple[dict[str, float], list[str]]:
    keys, failed = execute_experiments(profile, runs_root, jobs, console)
    return measure(runs_root, keys), failed


def _explain_machine(reference: Reference, console: Any) -> None:
    """Name the CPUs when they differ: band 0 holds on x86-64 CPUs with AVX2 of the
    reference's vendor (:func:`~benchmark.regression.reference.default_reference`)."""

    here = cpu_model()
    there = reference.machine.get("cpu")
    if there != here:
        console.print(f"note: the reference was measured on {there}, this is {here}; "
                      f"the bands hold on x86-64 CPUs with AVX2 of one vendor (see the reasons)")
