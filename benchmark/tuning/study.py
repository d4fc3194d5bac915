"""Optuna studies (``bench tune``) over the search spaces of ``search_spaces.yaml``.

A trial samples one value per key of the algorithm's search space, trains one run per
listed seed with those values as ``--set`` overrides (the profile fixes the budget), and
scores it:

- ``win_rate`` (default): each checkpoint is evaluated as soon as it is written (the
  experiment's opponents and rounds, epsilon = 0); a seed scores the mean over opponents
  of its final win rate (``stats.final_win_rate``: its last 20 % of checkpoints);
- ``normalised_return``: a seed scores the level of its training episodes' normalised
  return (``stats.series_level``: the mean of the last 20 %), the quantity of Fig. 10.

The trial's value is the mean over seeds. After every checkpoint the trial reports that
checkpoint's score at step ``seed_index * checkpoints_per_seed + k``, so that every trial
reports the same seed and checkpoint at a given step and the pruner compares like with
like; checkpoints written before learning starts are the pruner's warm-up.

Storage is any optuna storage: a SQLite file by default (``<runs>/tune/optuna.db``), an RDB
URL (``postgresql://...``) shared by workers on several machines, or a journal file. Every
``bench tune`` process on one storage and study name works on the same study, until it
holds ``--trials`` trials (running, finished, pruned or failed). A trial that raises or
scores NaN is recorded as failed and the study goes on. On RDB storages a heartbeat marks
the trial of a killed worker as failed, and running the command again carries on.
"""

from __future__ import annotations

import itertools
import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import optuna
import pandas as pd
import sqlalchemy.exc
from optuna.storages.journal import JournalFileBackend
from optuna.trial import TrialState

from benchmark.experiments.configs import (
    ConfigError,
    Experiment,
    Profile,
    RunConfig,
    load_hyperparams,
    resolve_run,
)
from benchmark.experiments.evaluation import evaluate_run
from benchmark.experiments.params_file import write_params_file
from benchmark.experiments.retention import evaluate_in_training
from benchmark.experiments.runs import RunPaths
from benchmark.experiments.training import train_run
from benchmark.reporting.stats import final_win_rate, series_level
from benchmark.tuning.search_spaces import suggest
from envs.files import exclusive_lock

OBJECTIVES: tuple[str, ...] = ("win_rate", "normalised_return")
PRUNERS: tuple[str, ...] = ("median", "none")
# States that count towards --trials: everything a worker has started.
COUNTED_STATES = (TrialState.COMPLETE, TrialState.PRUNED, TrialState.FAIL, TrialState.RUNNING)
# An RDB worker writes a heartbeat this often; a running trial silent for the grace
# period belongs to a killed worker and is marked failed by the next worker to start one.
HEARTBEAT_S = 60
GRACE_S = 180
# Study attributes that must match when a second worker joins a study.
STUDY_KEYS: tuple[str, ...] = ("algo", "scenario", "experiment", "reading", "profile", "seeds",
                               "objective", "overrides", "search_space")


@dataclass(frozen=True)
class Tuning:
    """What every trial of one study trains and how it is scored."""

    algo: str
    scenario: str
    experiment: Experiment
    profile_name: str
    profile: Profile
    seeds: tuple[int, ...]
    objective: str
    overrides: dict[str, Any]
    search_space: dict[str, Any]
    trials_root: Path
    reading: str | None = None
    """The reading of readings.yaml the trials train under (None: the experiment's own)."""

    @property
    def reading_name(self) -> str:
        return self.reading or self.experiment.reading

    def study_attrs(self) -> dict[str, Any]:
        return {
            "algo": self.algo, "scenario": self.scenario, "experiment": self.experiment.name,
            "reading": self.reading_name,
            "profile": self.profile_name, "seeds": list(self.seeds),
            "objective": self.objective, "overrides": self.overrides,
            "search_space": {k: v.model_dump() for k, v in self.search_space.items()},
        }


# -- storage and study ---------------------------------------------------------------------
def default_storage(runs_root: Path) -> str:
    path = (runs_root / "tune" / "optuna.db").resolve()
    return f"sqlite:///{path}"


def open_storage(url: str) -> optuna.storages.BaseStorage:
    """An optuna storage from ``--storage``: an RDB URL, a SQLite or a journal file path.

    SQLite waits up to two minutes for a lock (several workers on one file); RDB storages
    get a heartbeat so that a killed worker's trial ends as failed.
    """
    text = str(url)
    if text.startswith("journal:") or text.endswith((".log", ".journal")):

        path = Path(text.removeprefix("journal:")).expanduser()
        path.parent.mkdir(parents=True, exist_ok=True)
        return optuna.storages.JournalStorage(JournalFileBackend(str(path)))
    if "://" not in text:
        if not text.endswith((".db", ".sqlite", ".sqlite3")):
            raise ConfigError(f"--storage {text!r}: expected an RDB URL (sqlite:///FILE, "
                              f"postgresql://USER@HOST/DB, mysql://...), a SQLite file "
                              f"(*.db, *.sqlite) or a journal file (*.log or journal:PATH)")
        text = f"sqlite:///{Path(text).expanduser().resolve()}"
    if not text.startswith("sqlite:"):
        return _rdb_storage(text, {})
    database = text.split(":///", 1)[-1]
    if not database or database == ":memory:":
        return _rdb_storage(text, {})
    Path(database).parent.mkdir(parents=True, exist_ok=True)
    # Two workers creating the tables of one new file at once collide; a lock beside the
    # file lets one create them and the other find them.
    with exclusive_lock(f"{database}.lock"):
        return _rdb_storage(text, {"connect_args": {"timeout": 120}})


def _rdb_storage(url: str, engine_kwargs: dict[str, Any]) -> optuna.storages.RDBStorage:
    """RDBStorage, retried while another worker is creating the same tables."""

    for attempt in range(5):
        try:
            with warnings.catch_warnings():  # the heartbeat is marked experimental
                warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
                return optuna.storages.RDBStorage(url, engine_kwargs=engine_kwargs,
                                                  heartbeat_interval=HEARTBEAT_S,
                                                  grace_period=GRACE_S)
        except (sqlalchemy.exc.OperationalError, sqlalchemy.exc.IntegrityError,
                sqlalchemy.exc.ProgrammingError):
            if attempt == 4:
                raise
            time.sleep(0.5 * (attempt + 1))
        except (ImportError, sqlalchemy.exc.ArgumentError) as error:
            raise ConfigError(f"--storage {redacted(url)}: {error}") from None
    raise AssertionError("unreachable")


def redacted(url: str) -> str:
    """A storage URL without its password, for logs and params files."""
    if "://" not in url:
        return url
    try:
        from sqlalchemy.engine import make_url

        return make_url(url).render_as_string(hide_password=True)
    except Exception:
        return url


def make_pruner(name: str, warmup_steps: int) -> optuna.pruners.BasePruner:
    if name == "none":
        return optuna.pruners.NopPruner()
    if name == "median":
        return optuna.pruners.MedianPruner(n_warmup_steps=warmup_steps)
    raise ConfigError(f"--pruner {name!r}: allowed: {', '.join(PRUNERS)}")


def open_study(tuning: Tuning, storage: optuna.storages.BaseStorage, name: str,
               sampler: optuna.samplers.BaseSampler,
               pruner: optuna.pruners.BasePruner) -> optuna.Study:
    """Create the study, or join it; a study made for other settings is refused."""
    study = optuna.create_study(storage=storage, study_name=name, direction="maximize",
                                sampler=sampler, pruner=pruner, load_if_exists=True)
    wanted = tuning.study_attrs()
    stored = study.user_attrs
    # A worker that joins while another is still writing these sees only some of them.
    differs = [key for key in STUDY_KEYS if key in stored and stored[key] != wanted[key]]
    if differs:
        raise ConfigError(f"study {name!r} was created with other settings (differs in: "
                          f"{', '.join(differs)}); pass another --study or the same settings")
    for key in STUDY_KEYS:
        if key not in stored:
            study.set_user_attr(key, wanted[key])
    return study


# -- one trial -------------------------------------------------------------------------------
def checkpoints_per_seed(config: RunConfig) -> int:
    return math.ceil(config.timesteps / config.checkpoint_every)


def warmup_steps(config: RunConfig) -> int:
    """Checkpoints of the first seed written before the first gradient step."""
    starts = int(config.hyperparams.get("learning_starts", 0))
    return min(starts // config.checkpoint_every, checkpoints_per_seed(config))


def checkpoint_win_rate(record: dict[str, Any]) -> float:
    """Mean win fraction over the opponents of one evaluation record."""
    rounds = int(record["rounds"])
    return float(np.mean([score["wins"] / rounds for score in record["opponents"].values()]))


def seed_score(paths: RunPaths, objective: str) -> float:
    """A finished run's score (see the module docstring); NaN when there is nothing to score."""

    if objective == "win_rate":
        records = paths.evaluations()
        if not records:
            return math.nan
        opponents = list(records[0]["opponents"])
        return float(np.mean([
            final_win_rate([r["opponents"][name]["wins"] / r["rounds"] for r in records])
            for name in opponents]))
    if not paths.episodes_csv.is_file():
        return math.nan
    returns = pd.read_csv(paths.episodes_csv)["normalised_return"].to_numpy(dtype=float)
    return series_level(returns)


def train_seed(trial: optuna.Trial, tuning: Tuning, config: RunConfig, paths: RunPaths,
               first_step: int) -> float:
    """Train one seed of a trial, reporting after every checkpoint; its score.

    Raises ``optuna.TrialPruned`` when the pruner stops the trial after a checkpoint.
    """

    steps = itertools.count(first_step)

    def on_checkpoint(timesteps: int) -> None:
        if tuning.objective == "win_rate":
            record = evaluate_in_training(paths, timesteps)  # training's draws untouched
            value = checkpoint_win_rate(record)
        else:
            frame = pd.read_csv(paths.episodes_csv)
            value = series_level(frame["normalised_return"].to_numpy(dtype=float))
        step = next(steps)
        if math.isfinite(value):
            trial.report(value, step)
            if trial.should_prune():
                raise optuna.TrialPruned(f"pruned after {timesteps} steps of seed "
                                         f"{config.seed} (value {value:.4f})")

    train_run(config, paths, on_checkpoint=on_checkpoint)
    if tuning.objective == "win_rate":
        evaluate_run(paths)  # writes eval_done.json; every checkpoint is evaluated already
    return seed_score(paths, tuning.objective)


def trial_objective(tuning: Tuning) -> Callable[[optuna.Trial], float]:
    """The function optuna calls per trial: suggest, train every seed, score."""

    def objective(trial: optuna.Trial) -> float:
        values = suggest(trial, tuning.search_space)
        overrides = {**tuning.overrides, **values}
        trial.set_user_attr("overrides", values)
        root = tuning.trials_root / f"trial_{trial.number:04d}"
        trial.set_user_attr("runs", str(root))
        hyperparams = load_hyperparams()
        scores: dict[str, float] = {}
        try:
            for index, seed in enumerate(tuning.seeds):
                config = resolve_run(tuning.experiment, tuning.algo, tuning.scenario, seed,
                                     tuning.profile_name, tuning.profile, hyperparams,
                                     overrides, reading=tuning.reading_name)
                paths = RunPaths.of_config(root, config)
                scores[str(seed)] = train_seed(trial, tuning, config, paths,
                                               index * checkpoints_per_seed(config))
                trial.set_user_attr("seed_scores", scores)
        except optuna.TrialPruned:
            raise
        except Exception as error:  # optuna records the trial as failed and goes on
            trial.set_user_attr("fail_reason", f"{type(error).__name__}: {error}")
            raise
        value = float(np.mean(list(scores.values())))
        if not math.isfinite(value):  # optuna records a NaN value as a failed trial
            trial.set_user_attr("fail_reason", f"the score is not finite: {scores}")
        return value

    return objective


def optimize(study: optuna.Study, tuning: Tuning, trials: int,
             on_trial: Callable[[optuna.Study, optuna.trial.FrozenTrial], None] | None = None,
             ) -> int:
    """Run trials until the study holds ``trials`` (counting every worker's); how many ran."""
    objective = trial_objective(tuning)
    callbacks = [on_trial] if on_trial is not None else None
    ran = 0
    while len(study.get_trials(deepcopy=False, states=COUNTED_STATES)) < trials:
        study.optimize(objective, n_trials=1, catch=(Exception,), callbacks=callbacks,
                       gc_after_trial=True)
        ran += 1
    return ran


# -- best trial ------------------------------------------------------------------------------
def write_best(study: optuna.Study, storage_url: str, out: Path) -> tuple[Path, Any]:
    """The best complete trial as a params file for ``bench train/reproduce --params``."""

    complete = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    if not complete:
        raise ConfigError(f"study {study.study_name!r} has no complete trial yet "
                          f"({len(study.trials)} trial(s) in other states)")
    best = study.best_trial
    attrs = study.user_attrs
    params = best.user_attrs.get("overrides", best.params)
    source = {
        "study": study.study_name,
        "storage": redacted(storage_url),
        "trial": best.number,
        "value": best.value,
        "objective": attrs.get("objective"),
        "scenario": attrs.get("scenario"),
        "experiment": attrs.get("experiment"),
        "profile": attrs.get("profile"),
        "seeds": attrs.get("seeds"),
        "seed_scores": best.user_attrs.get("seed_scores"),
        "complete_trials": len(complete),
        "written_utc": datetime.now(UTC).isoformat(timespec="seconds"),
    }
    algo = attrs.get("algo")
    if algo is None:
        raise ConfigError(f"study {study.study_name!r} was not made by bench tune "
                          f"(no 'algo' study attribute)")
    return write_params_file(out, algo, params, source), best


