"""The runs an invocation of ``bench reproduce`` needs: planned from the experiments, each
once, longest first, and refused where a finished run was stored under another config.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from benchmark.experiments.configs import (
    ConfigError,
    Experiment,
    RunConfig,
    load_experiment,
    load_hyperparams,
    load_profile,
    resolve_run,
)
from benchmark.experiments.runs import RunPaths
from benchmark.experiments.training import check_stored_config

# Rough cost per decision relative to DQN, used only to start the longest runs first.
_COST_ORDER = {"lstm_dqn_her": 4.0, "lstm_dqn": 3.5, "ddqn": 2.0, "dueling_dqn": 1.2, "dqn": 1.0}


@dataclass(frozen=True)
class PlannedRun:
    """One run of an experiment, with its resolved config and directory."""

    config: RunConfig
    paths: RunPaths

    @property
    def label(self) -> str:
        c = self.config
        return f"{c.group} {c.algo} {c.scenario} seed {c.seed}"

    @property
    def finished(self) -> bool:
        return self.paths.finished


def plan_runs(experiments: Sequence[str], profile_name: str, seeds: Sequence[int] | None,
              runs_root: Path, overrides: dict[str, Any] | None = None,
              params: Mapping[str, Mapping[str, Any]] | None = None,
              variants: Sequence[str] | None = None,
              algorithms: Sequence[str] | None = None,
              reading: str | None = None) -> list[PlannedRun]:
    """The runs the named experiments need, each once, longest first.

    ``params`` maps an algorithm to its tuned overrides (``--params`` files); ``overrides``
    (``--set``) apply to every run and win over them. ``variants`` keeps only the runs of
    those variants of experiments that have variants (``--variants``), ``algorithms`` only
    the runs of those algorithms (``--algorithms``). ``reading`` (``--reading``) replaces
    each experiment's own reading (readings.yaml).

    An experiment with ``uses`` (Fig. 12) adds the runs it draws on from the other one.
    A finished run stored under a different config is an error (see
    :func:`benchmark.experiments.training.check_stored_config`), never silently mixed in.
    """

    profile = load_profile(profile_name)
    for name in variants or []:
        if not any(name in getattr(load_experiment(e), "variants", {}) for e in experiments):
            raise ConfigError(f"--variants {name!r}: no experiment named has that variant")
    hyperparams = load_hyperparams()
    seeds = list(seeds) if seeds else list(profile.seeds)
    wanted: dict[tuple[str, str | None, str, str, int], Experiment] = {}
    for name in experiments:
        experiment = load_experiment(name)
        if isinstance(experiment, Experiment):
            pairs = [(experiment, a, s)
                     for a in experiment.trained_algorithms for s in experiment.scenarios]
        else:
            source = load_experiment(experiment.uses.experiment)
            assert isinstance(source, Experiment)
            pairs = [(source, a, s) for a in experiment.uses.algorithms
                     for s in experiment.uses.scenarios]
        for source, algo, scenario in pairs:
            if algorithms and algo not in algorithms:
                continue
            for variant in source.variants_of(algo):
                if variants and variant is not None and variant not in variants:
                    continue
                for seed in seeds:
                    wanted.setdefault((source.name, variant, algo, scenario, int(seed)), source)
    planned = []
    for (_, variant, algo, scenario, seed), experiment in wanted.items():
        tuned = dict((params or {}).get(algo, {}))
        config = resolve_run(experiment, algo, scenario, seed, profile_name, profile,
                             hyperparams, {**tuned, **(overrides or {})}, variant, reading)
        paths = RunPaths.of_config(runs_root, config)
        check_stored_config(config, paths)
        planned.append(PlannedRun(config, paths))
    planned.sort(key=lambda r: (-_COST_ORDER.get(r.config.algo, 1.0), r.label))
    return planned


def unfinished_runs(experiments: Sequence[str], profile_name: str, seeds: Sequence[int] | None,
                    runs_root: Path, reading: str | None = None) -> list[PlannedRun]:
    """The runs ``bench reproduce`` would plan for these experiments (under ``reading``,
    default their own) that are not finished under ``runs_root``, in directory order (what
    a report built from it lacks)."""
    planned = plan_runs(experiments, profile_name, seeds, runs_root, reading=reading)
    return sorted((run for run in planned if not run.finished),
                  key=lambda r: r.paths.root.parts[-4:])


def parse_shard(text: str) -> tuple[int, int]:
    """``"K/N"`` -> ``(K, N)`` with 1 <= K <= N (``--shard``)."""
    k, sep, n = text.partition("/")
    try:
        shard = (int(k), int(n))
    except ValueError:
        shard = (0, 0)
    if not sep or not 1 <= shard[0] <= shard[1]:
        raise ConfigError(f"--shard {text!r}: expected K/N with 1 <= K <= N, e.g. 1/4")
    return shard


def shard_of(planned: Sequence[PlannedRun], k: int, n: int) -> list[PlannedRun]:
    """The K-th of N disjoint shards of ``planned`` (K from 1), in ``planned``'s order.

    Runs are dealt round-robin in the order of their directories, which depends only on
    what was planned, never on what is finished: the N shards of one plan, run on any
    machines on any days, together train every run once.
    """
    canonical = sorted(planned, key=lambda r: r.paths.root.parts[-4:])
    mine = {id(run) for run in canonical[k - 1::n]}
    return [run for run in planned if id(run) in mine]
