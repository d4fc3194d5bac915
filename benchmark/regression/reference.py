"""The regression reference of ``bench check``: a small fixed-seed experiment's metrics,
compared with a committed reference so that a change that moves a learning result is
caught in CI.

The runs are those of Figs. 10 and 11 at a profile (``smoke`` by default), planned and
executed by ``bench reproduce``'s own functions; the metrics are read back through
:mod:`benchmark.reporting.results` and computed with the report's definitions
(:mod:`benchmark.reporting.tables` and :mod:`benchmark.reporting.stats`), so a number
that moves here moves in REPORT.md too.

The reference (``reports/reference/<profile>.json``, schema :class:`Reference`) holds each
metric's value, a band per metric kind with the reason for its width (a metric may carry
a band and reason of its own instead), and the history of every update. ``--update
--reason TEXT`` writes the measured values (a missing reference file is created that way),
keeps every band and reason, and appends what changed to the history; to widen a band,
edit the file and say why in its reason.

The runs execute under the portable kernel settings (:mod:`benchmark.experiments.portable_kernels`),
with which the smoke results were bitwise identical on every CPU variant measured, so the
bands are 0 (the measurements are written beside them). Other commands keep the faster
library defaults, so their smoke runs can differ from the check's in the last bits.

Exit codes: 0 every metric within its band, 1 a metric moved (or is missing on one side),
2 usage or config error.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import Field, model_validator

from benchmark.experiments.configs import PAPER_READING, ConfigError, validate_model
from benchmark.experiments.execution import execute_planned
from benchmark.experiments.machine import cpu_vendor, package_differences, packages_digest
from benchmark.experiments.planning import plan_runs
from benchmark.experiments.portable_kernels import PORTABLE_KERNELS, portable_kernels
from benchmark.experiments.runs import read_json, write_json_atomic
from benchmark.reporting import stats, tables
from benchmark.reporting.report_file import markdown_table
from benchmark.reporting.results import Results, load_results
from envs.config_files import StrictModel

EXPERIMENTS: tuple[str, ...] = ("fig10", "fig11")
"""The experiments that train (Fig. 12 replays Fig. 10's runs and adds no metric)."""
REFERENCE_DIR: Path = Path("reports") / "reference"
CONVERGENCE_OPPONENT: str = "expert"
"""Fig. 11's convergence episode is that of the wins against this opponent (as the report)."""
RELATIVE_SLACK: float = 1e-9
"""A band is widened by this fraction of itself, so that a difference equal to the band
in decimal (0.4 - 0.3 against 0.1) is not failed by binary rounding; a band of 0 stays 0."""

_MEASURED_REASON = (
    "0: bitwise reproducible under bench check's portable kernel settings (MKL_CBWR=COMPATIBLE, "
    "ONEDNN_MAX_CPU_ISA=AVX2; benchmark/portable_kernels.py). Measured 2026-12-12 on an Intel "
    "Xeon (AVX-512, torch 2.13.0+cpu, numba 0.68.1): separate processes, "
    "NUMBA_CPU_NAME=generic/haswell, OMP_NUM_THREADS=2 and an emulated AVX2-only CPU "
    "(ATEN_CPU_CAPABILITY=avx2, MKL_ENABLE_INSTRUCTIONS=AVX2, NPY_DISABLE_CPU_FEATURES) gave "
    "identical episodes, evaluations and weights. Without the two settings oneMKL's and "
    "oneDNN's AVX2 kernels changed 30 of 75 stored results (hits_blue 80 -> 69, a "
    "convergence episode 35 -> NaN). Not covered: CPUs without AVX2 "
    "(ATEN_CPU_CAPABILITY=default changed 48 of 75), non-x86 CPUs, and other CPU vendors "
    "(an AMD EPYC moved 9 of 110 metrics under every setting tried): each vendor has its "
    "own reference (default_reference)."
)
METRIC_KINDS: tuple[str, ...] = ("final_win_rate", "final_normalised_return",
                                 "convergence_episode", "hits_red", "hits_blue", "episodes")


def default_reference(profile: str, directory: Path = REFERENCE_DIR,
                      vendor: str | None = None) -> Path:
    """The reference ``bench check`` compares with: ``<profile>.<vendor>.json`` where this
    CPU's vendor has one of its own, else ``<profile>.json``.

    Under the portable kernel settings a seed gives the same bits on CPUs of one vendor,
    but not across vendors: an AMD EPYC moved 9 of the smoke profile's 110 metrics
    against the Intel Xeon that measured ``smoke.json`` (``AuthenticAMD`` has its own)."""
    own = directory / f"{profile}.{vendor or cpu_vendor()}.json"
    return own if own.is_file() else directory / f"{profile}.json"


class CheckError(ValueError):
    """A usage or reference-file problem; the message names the flag or file and field."""


# -- the reference file ----------------------------------------------------------------------
class Band(StrictModel):
    """How far a metric may move, and why that far."""

    band: float = Field(ge=0)
    reason: str = Field(min_length=1)


DEFAULT_BANDS: dict[str, Band] = {kind: Band(band=0.0, reason=_MEASURED_REASON)
                                  for kind in METRIC_KINDS}
"""The band of each metric kind (the part of a metric name after ``seed_N/``) in a new
reference, and for a kind new to an existing one."""


class MetricEntry(StrictModel):
    """One metric of a reference: ``value`` null is NaN (a series that never converged).

    ``band`` and ``reason`` (together) give this metric a band of its own instead of its
    kind's.
    """

    value: float | None
    band: float | None = Field(default=None, ge=0)
    reason: str | None = Field(default=None, min_length=1)

    @model_validator(mode="after")
    def _band_with_reason(self) -> MetricEntry:
        if (self.band is None) != (self.reason is None):
            raise ValueError("band and reason go together: give both or neither")
        return self


class HistoryEntry(StrictModel):
    """One ``--update``: what it changed, ``{name: [old, new]}`` (null: absent or NaN)."""

    utc: str
    reason: str = Field(min_length=1)
    command: str
    changed: dict[str, tuple[float | None, float | None]]
    packages_changed: list[str] = Field(default_factory=list)
    """``name old -> new`` for each installed package that differs from the previous
    reference's (a lock refresh)."""


class Reference(StrictModel):
    """``reports/reference/<profile>.json``."""

    profile: str
    command: str
    machine: dict[str, Any]
    environment: dict[str, str] = Field(default_factory=dict)
    """The kernel settings the runs were made under (``portable_kernels.PORTABLE_KERNELS``)."""
    packages: dict[str, str] = Field(default_factory=dict)
    """Every installed distribution, ``{name: version}``: under ``make test`` exactly
    ``requirements/lock.txt`` (empty in a reference made before the lock)."""
    packages_sha256: str | None = None
    """:func:`~benchmark.experiments.machine.packages_digest` of ``packages``: the lock's
    identity."""
    created_utc: str
    bands: dict[str, Band]
    """Band per metric kind, with the reason for its width."""
    metrics: dict[str, MetricEntry]
    history: list[HistoryEntry] = Field(default_factory=list)

    @model_validator(mode="after")
    def _every_metric_has_a_band(self) -> Reference:
        for name, entry in self.metrics.items():
            if entry.band is None and metric_kind(name) not in self.bands:
                raise ValueError(f"metric {name!r} has no band: its kind "
                                 f"{metric_kind(name)!r} is not in 'bands' "
                                 f"({', '.join(self.bands) or 'empty'}) and it has no "
                                 f"band and reason of its own")
        return self

    def band_of(self, name: str) -> Band:
        entry = self.metrics[name]
        if entry.band is not None and entry.reason is not None:
            return Band(band=entry.band, reason=entry.reason)
        return self.bands[metric_kind(name)]


def load_reference(path: Path) -> Reference:
    """The reference at ``path``; a missing or malformed file names the file and field."""

    if not path.is_file():
        raise CheckError(f"{path}: reference file not found; create it with "
                         f"bench check --update --reason TEXT")
    try:
        return validate_model(Reference, read_json(path), path)
    except ValueError as error:  # JSONDecodeError, ConfigError
        prefix = "" if isinstance(error, ConfigError) else f"{path}: not valid JSON: "
        raise CheckError(f"{prefix}{error}") from None


def save_reference(path: Path, reference: Reference) -> Path:
    """Write atomically: a kill mid-update leaves the previous reference whole."""
    data = reference.model_dump(mode="json")
    for entry in data["metrics"].values():  # a metric without a band of its own: value only
        if entry["band"] is None:
            del entry["band"], entry["reason"]
    return write_json_atomic(path, data)


def metric_kind(name: str) -> str:
    """``final_win_rate`` of ``fig11/dqn/fig9c/seed_0/final_win_rate/expert``."""
    parts = name.split("/")
    return parts[4] if len(parts) > 4 else name


def _stored(value: float) -> float | None:
    return None if math.isnan(value) else float(value)


def _loaded(value: float | None) -> float:
    return math.nan if value is None else float(value)


def updated_reference(previous: Reference | None, measured: Mapping[str, float], *,
                      profile: str, reason: str, command: str, machine: dict[str, Any],
                      now: str, packages: Mapping[str, str] | None = None) -> Reference:
    """``previous`` with the measured values, its bands (per kind and per metric) and their
    reasons kept, and one more history entry naming every value that changed. A kind new
    to the reference takes its band from :data:`DEFAULT_BANDS`; a metric no longer
    measured is dropped. ``packages`` is the installed package set the values were
    measured with (:func:`benchmark.experiments.machine.installed_packages`)."""

    old = previous.metrics if previous is not None else {}
    bands = dict(previous.bands) if previous is not None else {}
    metrics: dict[str, MetricEntry] = {}
    changed: dict[str, tuple[float | None, float | None]] = {}
    for name in sorted(measured):
        value = _stored(measured[name])
        entry = old.get(name)
        if entry is None:
            changed[name] = (None, value)
        elif entry.value != value:
            changed[name] = (entry.value, value)
        own = {} if entry is None else {"band": entry.band, "reason": entry.reason}
        metrics[name] = MetricEntry(value=value, **own)
        kind = metric_kind(name)
        if kind not in bands and (entry is None or entry.band is None):
            bands[kind] = DEFAULT_BANDS.get(kind, Band(band=0.0, reason="no default band"))
    for name in sorted(set(old) - set(measured)):
        changed[name] = (old[name].value, None)
    packages = dict(packages or {})
    packages_changed = package_differences(previous.packages if previous is not None else {},
                                           packages)
    history = list(previous.history) if previous is not None else []
    history.append(HistoryEntry(utc=now, reason=reason, command=command, changed=changed,
                                packages_changed=packages_changed))
    return Reference(profile=profile, command=f"bench check --profile {profile}",
                     machine=machine, environment=dict(PORTABLE_KERNELS), packages=packages,
                     packages_sha256=packages_digest(packages) if packages else None,
                     created_utc=previous.created_utc if previous is not None else now,
                     bands=bands, metrics=metrics, history=history)


# -- comparison ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Moved:
    """A metric outside its band; ``None`` on a side means the metric is absent there."""

    name: str
    reference: float | None
    measured: float | None
    band: float | None
    reason: str


def within_band(reference: float, measured: float, band: float) -> bool:
    """``|measured - reference| <= band``; NaN matches only NaN."""
    if math.isnan(reference) or math.isnan(measured):
        return math.isnan(reference) and math.isnan(measured)
    return abs(measured - reference) <= band * (1.0 + RELATIVE_SLACK)


def compare(reference: Reference, measured: Mapping[str, float]) -> list[Moved]:
    """Every metric that moved out of its band, or exists on one side only, by name."""
    moved = []
    for name in sorted(set(reference.metrics) | set(measured)):
        entry = reference.metrics.get(name)
        if entry is None:
            moved.append(Moved(name, None, measured[name], None,
                               "not in the reference (bench check --update adds it)"))
            continue
        band = reference.band_of(name)
        if name not in measured:
            moved.append(Moved(name, _loaded(entry.value), None, band.band,
                               "not measured by this run"))
        elif not within_band(_loaded(entry.value), measured[name], band.band):
            moved.append(Moved(name, _loaded(entry.value), measured[name], band.band,
                               band.reason))
    return moved


def _number(value: float | None) -> str:
    if value is None:
        return "missing"
    if math.isnan(value):
        return "NaN"
    # every digit: with a band of 0, two values that print alike must be alike
    return str(int(value)) if value.is_integer() else repr(float(value))


def moved_table(moved: Iterable[Moved]) -> str:
    """A plain Markdown table (no wrapping, so every metric name stays greppable in logs)."""

    rows = [(m.name, _number(m.reference), _number(m.measured),
             "–" if m.band is None else f"{m.band:g}", m.reason) for m in moved]
    return "\n".join(markdown_table(("metric", "reference", "measured", "band", "reason"),
                                    rows))


# -- measuring -------------------------------------------------------------------------------
def _run_name(experiment: str, algo: str, scenario: str, seed: int) -> str:
    return f"{experiment}/{algo}/{scenario}/seed_{int(seed)}"


def _only_runs(results: Any, keys: set[tuple[str, str, str, int]]) -> Any:
    """``results`` narrowed to the runs of ``keys`` (a kept --runs folder may hold more)."""

    def narrowed(frame: Any) -> Any:
        wanted = [(e, a, s, int(n)) in keys for e, a, s, n in
                  zip(frame["experiment"], frame["algo"], frame["scenario"], frame["seed"],
                      strict=True)]
        return frame[wanted] if len(frame) else frame

    return Results(runs=narrowed(results.runs), episodes=narrowed(results.episodes),
                   evaluations=narrowed(results.evaluations), manifest=results.manifest)


def measure(runs_root: Path, keys: set[tuple[str, str, str, int]] | None = None
            ) -> dict[str, float]:
    """Every metric of the finished runs under ``runs_root`` (optionally only ``keys``).

    Per run: the final win rate against each evaluation opponent
    (``tables.final_win_rates``); the convergence episode as the report defines it for
    the run's figure (Fig. 10: smoothed normalised return; Fig. 11: smoothed wins against
    the expert per checkpoint); the final normalised return (Fig. 10's level of the
    smoothed curve, the same smoothing and level applied to a Fig. 11 run's episodes);
    total hits by red and by blue over training; training episodes.
    """

    results = load_results(runs_root)
    if keys is not None:
        results = _only_runs(results, keys)
    metrics: dict[str, float] = {}
    for row in tables.final_win_rates(results).itertuples(index=False):
        name = _run_name(row.experiment, row.algo, row.scenario, row.seed)
        metrics[f"{name}/final_win_rate/{row.opponent}"] = float(row.final_win_rate)
    for row in tables.fig10_convergence_per_seed(results).itertuples(index=False):
        name = _run_name("fig10", row.algo, row.scenario, row.seed)
        metrics[f"{name}/convergence_episode"] = float(row.convergence_episode)
        metrics[f"{name}/final_normalised_return"] = float(row.level)
    fig11 = tables.fig11_convergence_per_seed(results, CONVERGENCE_OPPONENT)
    for row in fig11.itertuples(index=False):
        name = _run_name("fig11", row.algo, tables.fig11_scenario(), row.seed)
        metrics[f"{name}/convergence_episode"] = float(row.convergence_episode)
    episodes = results.episodes
    for key, run in episodes.groupby(["experiment", "algo", "scenario", "seed"], sort=True):
        name = _run_name(*key)
        run = run.sort_values("episode")
        if key[0] != "fig10":
            returns = run["normalised_return"].to_numpy(dtype=float)
            smoothed = stats.smooth(returns, stats.fig10_smoothing_window(returns.size))
            metrics[f"{name}/final_normalised_return"] = stats.series_level(smoothed)
        metrics[f"{name}/hits_red"] = float(run["hits_red"].sum())
        metrics[f"{name}/hits_blue"] = float(run["hits_blue"].sum())
        metrics[f"{name}/episodes"] = float(len(run))
    return dict(sorted(metrics.items()))


def execute_experiments(profile: str, runs_root: Path, jobs: int, console: Any
                        ) -> tuple[set[tuple[str, str, str, int]], list[str]]:
    """Plan and run (what is not finished of) Figs. 10 and 11 at ``profile``, exactly as
    ``bench reproduce --reading paper`` does; the keys of the planned runs and the labels of
    failed ones. The check pins the paper-literal reading, the one every vendor's reference
    was measured in: it guards the code, whichever reading the experiments default to."""

    planned = plan_runs(EXPERIMENTS, profile, None, runs_root, reading=PAPER_READING)
    todo = [run for run in planned if not run.finished]
    settings = " ".join(f"{key}={value}" for key, value in PORTABLE_KERNELS.items())
    console.print(f"bench check: {len(planned)} runs of {' '.join(EXPERIMENTS)} at profile "
                  f"{profile} ({len(planned) - len(todo)} already finished), {jobs} job(s), "
                  f"{settings}")
    with portable_kernels():
        _, failed = execute_planned(todo, jobs, console)
    keys = {(run.config.experiment, run.config.algo, run.config.scenario, run.config.seed)
            for run in planned}
    return keys, failed


def packages_note(reference: Reference, here: Mapping[str, str]) -> str | None:
    """Why this environment is not the reference's, in one line, or None when it is.

    Results are pinned to the bit, so this is said before any metric is compared."""

    if not reference.packages:
        return ("records no package set (made before requirements/lock.txt); "
                "bench check --update records it")
    if dict(here) == reference.packages:
        return None
    differences = package_differences(reference.packages, dict(here))
    shown = ", ".join(differences[:6]) + (f" and {len(differences) - 6} more"
                                          if len(differences) > 6 else "")
    return (f"measured with packages sha256 {(reference.packages_sha256 or '')[:12]}, this "
            f"environment has {packages_digest(dict(here))[:12]}: {shown}")


