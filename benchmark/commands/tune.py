"""``bench tune``: an optuna study over an algorithm's search space, or its best trial."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import optuna
import torch as th
from optuna.trial import TrialState
from rich.console import Console

from benchmark.commands.console import print_error
from benchmark.experiments.configs import (
    ALGORITHM_ORDER,
    ConfigError,
    load_hyperparams,
    load_profile,
    parse_overrides,
    resolve_run,
)
from benchmark.experiments.training import training_experiment
from benchmark.tuning.samplers import make_sampler
from benchmark.tuning.search_spaces import load_search_space
from benchmark.tuning.study import (
    OBJECTIVES,
    PRUNERS,
    Tuning,
    default_storage,
    make_pruner,
    open_storage,
    open_study,
    optimize,
    redacted,
    warmup_steps,
    write_best,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("algo", nargs="?", choices=ALGORITHM_ORDER,
                        help="algorithm to tune (not needed with --best)")
    parser.add_argument("--scenario", default="fig9c", help="starting posture (default fig9c)")
    parser.add_argument("--profile", default="quick",
                        help="budget of each run, from profiles.yaml (default quick)")
    parser.add_argument("--trials", type=int, default=20,
                        help="trials the study should hold, over all workers (default 20)")
    parser.add_argument("--seeds", type=int, nargs="+", default=None,
                        help="seeds every trial trains (default: the profile's)")
    parser.add_argument("--storage", default=None,
                        help="optuna storage: RDB URL, SQLite file or journal file "
                             "(default sqlite:///<runs>/tune/optuna.db)")
    parser.add_argument("--study", default=None,
                        help="study name (default ALGO-SCENARIO-PROFILE); workers with the "
                             "same storage and name share the study")
    parser.add_argument("--objective", choices=OBJECTIVES, default="win_rate",
                        help="what a trial maximises (default win_rate)")
    parser.add_argument("--sampler", choices=("tpe", "random"), default="tpe",
                        help="optuna sampler (default tpe)")
    parser.add_argument("--sampler-seed", type=int, default=0,
                        help="trial n is sampled with seed SAMPLER_SEED + n (default 0)")
    parser.add_argument("--pruner", choices=PRUNERS, default="median",
                        help="optuna pruner (default median)")
    parser.add_argument("--search-space", type=Path, default=None,
                        help="search-space file (default paper_configs/search_spaces.yaml)")
    parser.add_argument("--experiment", default=None,
                        help="experiment config (default: the one that lists the scenario)")
    parser.add_argument("--reading", default=None, metavar="NAME",
                        help="reading of paper_configs/readings.yaml the trials train under "
                             "(paper: the paper-literal one); default: the experiment's own")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help="fixed override of every trial (as bench train)")
    parser.add_argument("--runs", type=Path, default=Path("runs"),
                        help="trial runs go to <runs>/tune/<study>/ (default runs/)")
    parser.add_argument("--best", action="store_true",
                        help="write the best trial of --study as a params file and stop")
    parser.add_argument("--out", type=Path, default=None,
                        help="params file of --best (default <runs>/tune/<study>.best.yaml)")


def resolve_tuning(args: argparse.Namespace, study_name: str) -> Tuning:
    experiment = training_experiment(args.experiment, args.scenario)
    profile = load_profile(args.profile)
    seeds = tuple(int(s) for s in (args.seeds or profile.seeds))
    overrides = parse_overrides(args.overrides)
    space = load_search_space(args.algo, args.search_space)
    clash = sorted(set(space) & set(overrides))
    if clash:
        raise ConfigError(f"--set {', '.join(clash)}: also in the search space; a key is "
                          f"either tuned or fixed")
    return Tuning(args.algo, args.scenario, experiment, args.profile, profile, seeds,
                  args.objective, overrides, space, args.runs / "tune" / study_name,
                  getattr(args, "reading", None))


def run(args: argparse.Namespace) -> int:
    console = Console(highlight=False)
    storage_url = args.storage or default_storage(args.runs)
    try:
        if args.best:
            if args.study is None:
                raise ConfigError("--best needs --study NAME")
            storage = open_storage(storage_url)
            study = optuna.load_study(study_name=args.study, storage=storage)
            out = args.out or args.runs / "tune" / f"{args.study}.best.yaml"
            path, best = write_best(study, storage_url, out)
            console.print(f"best of {args.study!r}: trial {best.number}, value "
                          f"{best.value:.4f}; params file {path}")
            return 0
        if args.algo is None:
            raise ConfigError("ALGO is required unless --best is given")
        if args.trials < 1:
            raise ConfigError(f"--trials must be at least 1, got {args.trials}")
        study_name = args.study or f"{args.algo}-{args.scenario}-{args.profile}"
        tuning = resolve_tuning(args, study_name)
        storage = open_storage(storage_url)
    except (ConfigError, KeyError) as error:
        print_error(console, error)
        return 2


    th.set_num_threads(1)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    first = resolve_run(tuning.experiment, tuning.algo, tuning.scenario, tuning.seeds[0],
                        tuning.profile_name, tuning.profile, load_hyperparams(),
                        tuning.overrides, reading=tuning.reading_name)
    try:
        study = open_study(tuning, storage, study_name,
                           make_sampler(args.sampler, args.sampler_seed),
                           make_pruner(args.pruner, warmup_steps(first)))
    except ConfigError as error:
        print_error(console, error)
        return 2
    console.print(f"study {study_name!r} on {redacted(storage_url)}: {len(study.trials)} "
                  f"trial(s) stored, up to {args.trials}; {tuning.algo} {tuning.scenario}, "
                  f"profile {tuning.profile_name}, seeds {list(tuning.seeds)}, objective "
                  f"{tuning.objective}")
    ran = optimize(study, tuning, args.trials, lambda s, t: console.print(_trial_line(t)))
    console.print(f"{ran} trial(s) run here; {_state_counts(study)}")
    if ran and study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        best = study.best_trial
        console.print(f"best so far: trial {best.number}, value {best.value:.4f}, "
                      f"{best.user_attrs.get('overrides', best.params)}")
    return 0


def _trial_line(trial: optuna.trial.FrozenTrial) -> str:
    """``trial 3 complete value 0.1200 (seed 0: 0.1, seed 1: 0.14); lr=0.001 ...``."""
    value = "" if trial.value is None else f" value {trial.value:.4f}"
    scores = ", ".join(f"seed {seed}: {score:.4g}"
                       for seed, score in trial.user_attrs.get("seed_scores", {}).items())
    params = " ".join(f"{key}={_short(value)}" for key, value in
                      trial.user_attrs.get("overrides", trial.params).items())
    line = f"trial {trial.number} {trial.state.name.lower()}{value} ({scores}); {params}"
    if trial.state == TrialState.FAIL:
        reason = str(trial.user_attrs.get("fail_reason", "")).strip().splitlines()
        line += f"; {reason[-1] if reason else 'failed'}"
    return line


def _short(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value).replace(" ", "")


def _state_counts(study: optuna.Study) -> str:
    counts: dict[str, int] = {}
    for trial in study.get_trials(deepcopy=False):
        counts[trial.state.name.lower()] = counts.get(trial.state.name.lower(), 0) + 1
    return ", ".join(f"{n} {state}" for state, n in sorted(counts.items())) or "no trials"
