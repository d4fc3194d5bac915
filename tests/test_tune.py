"""``bench tune``: search spaces, seeded sampling, studies on SQLite, PostgreSQL and journal
storage with concurrent workers, pruning, failed trials, and the ``--best`` params file
that ``bench train`` and ``bench reproduce`` read back."""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import optuna
import pytest
import yaml
from optuna.trial import TrialState

from benchmark.commands import tune as tune_command
from benchmark.experiments.configs import (
    ALGORITHM_ORDER,
    ConfigError,
    load_experiment,
    load_hyperparams,
    load_profile,
    resolve_run,
)
from benchmark.experiments.params_file import load_params_file, overrides_by_algorithm
from benchmark.experiments.runs import RunPaths, read_json
from benchmark.tuning import study as tune
from benchmark.tuning.samplers import make_sampler
from benchmark.tuning.search_spaces import (
    CategoricalDimension,
    FloatDimension,
    IntDimension,
    load_search_space,
    suggest,
)

pytestmark = pytest.mark.xdist_group("tune")


def _bench(*args: str) -> list[str]:
    return [sys.executable, "-m", "benchmark.cli", *args]


def _tune_args(runs: Path, storage: str, study: str, trials: int, *extra: str) -> list[str]:
    return _bench("tune", "dqn", "--scenario", "fig9c", "--profile", "smoke", "--reading",
                  "paper", "--seeds", "0", "--trials", str(trials), "--storage", storage,
                  "--study", study, "--runs", str(runs), *extra)


def _run(cmd: list[str], timeout: float = 600) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


# -- search spaces ---------------------------------------------------------------------------
@pytest.mark.parametrize("algo", ALGORITHM_ORDER)
def test_every_algorithm_has_a_search_space_whose_samples_stay_in_bounds(algo: str) -> None:
    space = load_search_space(algo)
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=1))
    for _ in range(20):
        values = suggest(study.ask(), space)
        assert set(values) == set(space)
        for name, dimension in space.items():
            value = values[name]
            if isinstance(dimension, CategoricalDimension):
                assert value in dimension.choices  # lists come back as lists
            else:
                assert isinstance(dimension, FloatDimension | IntDimension)
                assert dimension.low <= value <= dimension.high


def test_list_choices_are_stored_as_json_and_returned_as_lists() -> None:
    space = load_search_space("dqn")
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    trial = study.ask()
    values = suggest(trial, space)
    assert isinstance(values["policy_kwargs.net_arch"], list)
    assert isinstance(trial.params["policy_kwargs.net_arch"], str)


@pytest.mark.parametrize(("body", "expected"), [
    ({"dqn": {"learning_rat": {"type": "float", "low": 0.1, "high": 0.2}}}, "learning_rat"),
    ({"dqn": {"gamma": {"type": "float", "low": 0.9, "high": 0.8}}}, "low <= high"),
    ({"dqn": {"learning_rate": {"type": "float", "low": 0.0, "high": 0.1, "log": True}}},
     "log scale needs low > 0"),
    ({"dqn": {"gamma": {"type": "beta", "low": 0.8, "high": 0.9}}}, "dqn.gamma"),
    ({"pg": {"gamma": {"type": "float", "low": 0.8, "high": 0.9}}}, "unknown algorithm 'pg'"),
    ({"ddqn": {"gamma": {"type": "float", "low": 0.8, "high": 0.9}}}, "no search space for 'dqn'"),
])
def test_a_bad_search_space_names_the_file_and_the_field(tmp_path: Path, body: dict,
                                                         expected: str) -> None:
    path = tmp_path / "spaces.yaml"
    path.write_text(yaml.safe_dump(body))
    with pytest.raises(ConfigError) as error:
        load_search_space("dqn", path)
    assert str(path) in str(error.value)
    assert expected in str(error.value)


# -- sampling ------------------------------------------------------------------------------
def _sample(sampler: optuna.samplers.BaseSampler, study: optuna.Study) -> dict[str, Any]:
    trial = study.ask()
    params = suggest(trial, load_search_space("dqn"))
    study.tell(trial, params["gamma"])
    return params


def test_one_seed_fixes_a_study_and_two_workers_with_that_seed_propose_different_values(
) -> None:
    first, second = (optuna.create_study(sampler=make_sampler("tpe", 7)) for _ in range(2))
    assert ([_sample(first.sampler, first) for _ in range(3)]
            == [_sample(second.sampler, second) for _ in range(3)])
    # two workers on one study, each with its own sampler object and the same seed
    shared = optuna.create_study()
    workers = [make_sampler("tpe", 7), make_sampler("tpe", 7)]
    proposed = []
    for index in range(4):
        shared.sampler = workers[index % 2]
        proposed.append(_sample(shared.sampler, shared)["learning_rate"])
    assert len(set(proposed)) == 4


# -- one study through the CLI ----------------------------------------------------------------
@pytest.fixture(scope="module")
def sqlite_study(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str, str]:
    runs = tmp_path_factory.mktemp("tune")
    storage = f"sqlite:///{runs / 'study.db'}"
    done = _run(_tune_args(runs, storage, "cli", 3))
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return runs, storage, done.stdout


@pytest.mark.slow
def test_three_trials_train_evaluate_and_report_every_checkpoint(
        sqlite_study: tuple[Path, str, str]) -> None:
    runs, storage, stdout = sqlite_study
    study = optuna.load_study(study_name="cli", storage=storage)
    assert [t.state for t in study.trials] == [TrialState.COMPLETE] * 3
    assert "3 trial(s) run here; 3 complete" in " ".join(stdout.split())
    for trial in study.trials:
        paths = RunPaths.of(Path(trial.user_attrs["runs"]), "fig11", "dqn", "fig9c", 0)
        assert paths.train_done.is_file() and paths.eval_done.is_file()
        assert read_json(paths.config)["hyperparams"]["gamma"] == trial.params["gamma"]
        records = paths.evaluations()
        assert [r["timesteps"] for r in records] == [1000, 2000]
        # one report per checkpoint: the checkpoint's mean win fraction over the opponents
        assert trial.intermediate_values == {
            i: pytest.approx(tune.checkpoint_win_rate(r)) for i, r in enumerate(records)}
        assert trial.value == pytest.approx(tune.seed_score(paths, "win_rate"))
    assert study.user_attrs["algo"] == "dqn" and study.user_attrs["seeds"] == [0]


@pytest.mark.slow
def test_running_again_carries_on_up_to_trials_and_refuses_other_settings(
        sqlite_study: tuple[Path, str, str]) -> None:
    runs, storage, _ = sqlite_study
    again = _run(_tune_args(runs, storage, "cli", 3))
    assert again.returncode == 0, again.stderr[-2000:]
    assert "0 trial(s) run here" in again.stdout
    other = _run(_tune_args(runs, storage, "cli", 4, "--objective", "normalised_return"))
    assert other.returncode == 2
    assert "other settings" in other.stdout and "objective" in other.stdout


@pytest.mark.slow
def test_best_writes_a_params_file_that_train_and_reproduce_apply(
        sqlite_study: tuple[Path, str, str], tmp_path: Path) -> None:
    from benchmark.experiments.planning import plan_runs

    runs, storage, _ = sqlite_study
    out = tmp_path / "best.yaml"
    done = _run(_bench("tune", "--best", "--study", "cli", "--storage", storage,
                       "--out", str(out)))
    assert done.returncode == 0, done.stdout + done.stderr
    study = optuna.load_study(study_name="cli", storage=storage)
    tuned = load_params_file(out)
    assert tuned.algo == "dqn"
    assert tuned.source["trial"] == study.best_trial.number
    assert tuned.params == study.best_trial.user_attrs["overrides"]
    assert isinstance(tuned.params["policy_kwargs.net_arch"], list)

    trained = _run(_bench("train", "dqn", "--profile", "smoke", "--reading", "paper",
                          "--params", str(out),
                          "--set", "timesteps=200", "--set", "gamma=0.5",
                          "--runs", str(tmp_path / "runs")))
    assert trained.returncode == 0, trained.stdout + trained.stderr
    config = read_json(RunPaths.of(tmp_path / "runs", "fig11", "dqn", "fig9c", 0).config)
    assert config["hyperparams"]["learning_rate"] == tuned.params["learning_rate"]
    assert config["hyperparams"]["policy_kwargs"]["net_arch"] == \
        tuned.params["policy_kwargs.net_arch"]
    assert config["hyperparams"]["gamma"] == 0.5  # --set wins over the file

    planned = plan_runs(["fig11"], "smoke", [0], tmp_path / "planned",
                        params=overrides_by_algorithm([out]), reading="paper")
    by_algo = {run.config.algo: run.config.hyperparams for run in planned}
    assert by_algo["dqn"]["learning_rate"] == tuned.params["learning_rate"]
    assert by_algo["ddqn"]["learning_rate"] == 0.001  # other algorithms keep Table 3

    wrong = _run(_bench("train", "ddqn", "--profile", "smoke", "--params", str(out),
                        "--runs", str(tmp_path / "runs")))
    assert wrong.returncode == 2 and "not 'ddqn'" in wrong.stdout


@pytest.mark.slow
def test_optuna_dashboard_reads_the_study(sqlite_study: tuple[Path, str, str]) -> None:
    import io
    import json

    optuna_dashboard = pytest.importorskip("optuna_dashboard")
    _, storage, _ = sqlite_study
    app = optuna_dashboard.wsgi(storage)

    def get(path: str) -> Any:
        status: list[str] = []
        environ = {"REQUEST_METHOD": "GET", "PATH_INFO": path, "SERVER_NAME": "localhost",
                   "SERVER_PORT": "80", "wsgi.input": io.BytesIO(), "wsgi.url_scheme": "http",
                   "QUERY_STRING": ""}
        body = b"".join(app(environ, lambda s, h, *_: status.append(s)))
        assert status[0].startswith("200"), (path, status)
        return json.loads(body)

    studies = get("/api/studies")["study_summaries"]
    summary = next(s for s in studies if s["study_name"] == "cli")
    detail = get(f"/api/studies/{summary['study_id']}")
    assert len(detail["trials"]) == 3
    assert {p["name"] for p in detail["trials"][0]["params"]} >= {"learning_rate", "gamma"}


# -- concurrent workers ----------------------------------------------------------------------
def _two_workers(runs: Path, storage: str, trials: int) -> None:
    # 20 rounds per opponent: the workers' interplay is under test, not the scores
    workers = [subprocess.Popen(_tune_args(runs, storage, "shared", trials, "--set",
                                           "evaluation.rounds=20"),
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
               for _ in range(2)]
    outputs = [worker.communicate(timeout=900) for worker in workers]
    for worker, (stdout, stderr) in zip(workers, outputs, strict=True):
        assert worker.returncode == 0, stdout[-2000:] + stderr[-3000:]
    ran = [int(" ".join(out.split()).split(" trial(s) run here")[0].split()[-1])
           for out, _ in outputs]
    study = optuna.load_study(study_name="shared", storage=tune.open_storage(storage))
    numbers = sorted(t.number for t in study.trials)
    # every trial a worker ran is stored, once, complete; the two workers ran them all
    assert numbers == list(range(len(numbers)))
    assert trials <= len(numbers) <= trials + 1  # a worker may start one as the other ends
    assert sum(ran) == len(numbers)
    assert all(t.state == TrialState.COMPLETE for t in study.trials)
    assert len({t.params["learning_rate"] for t in study.trials}) == len(numbers)
    roots = {t.user_attrs["runs"] for t in study.trials}
    assert len(roots) == len(numbers)
    for root in roots:
        assert RunPaths.of(Path(root), "fig11", "dqn", "fig9c", 0).train_done.is_file()


@pytest.mark.slow
def test_two_workers_share_a_sqlite_study(tmp_path: Path) -> None:
    _two_workers(tmp_path, f"sqlite:///{tmp_path / 'shared.db'}", 4)


@pytest.mark.slow
def test_two_workers_share_a_journal_file_study(tmp_path: Path) -> None:
    _two_workers(tmp_path, str(tmp_path / "shared.log"), 4)


@pytest.mark.slow
def test_two_workers_share_a_postgresql_study(tmp_path: Path, postgres_url: str) -> None:
    _two_workers(tmp_path, postgres_url, 4)


# -- failures and pruning, in process ------------------------------------------------------------
def _tuning(tmp_path: Path, objective: str = "win_rate") -> tune.Tuning:
    args = argparse.Namespace(algo="dqn", scenario="fig9c", experiment=None, profile="smoke",
                              seeds=[0], overrides=[], search_space=None, objective=objective,
                              runs=tmp_path, reading="paper")
    return tune_command.resolve_tuning(args, "in-process")


def test_failed_and_nan_trials_are_recorded_as_failed_and_the_study_goes_on(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    outcomes = iter([math.nan, RuntimeError("diverged"), 0.25])

    def fake_train_seed(*_: Any) -> float:
        outcome = next(outcomes)
        if isinstance(outcome, Exception):
            raise outcome
        return outcome

    monkeypatch.setattr(tune, "train_seed", fake_train_seed)
    study = optuna.create_study(direction="maximize", sampler=make_sampler("tpe", 0))
    assert tune.optimize(study, _tuning(tmp_path), 3) == 3
    assert [t.state for t in study.trials] == [TrialState.FAIL, TrialState.FAIL,
                                               TrialState.COMPLETE]
    assert "not finite" in study.trials[0].user_attrs["fail_reason"]
    assert study.trials[1].user_attrs["fail_reason"] == "RuntimeError: diverged"
    assert study.best_value == 0.25


class _PruneEverything(optuna.pruners.BasePruner):
    def prune(self, study: optuna.Study, trial: optuna.trial.FrozenTrial) -> bool:
        return True


@pytest.mark.slow
@pytest.mark.parametrize("objective", ["win_rate", "normalised_return"])
def test_a_pruned_trial_stops_training_at_the_checkpoint_it_was_pruned(
        tmp_path: Path, objective: str) -> None:
    study = optuna.create_study(direction="maximize", pruner=_PruneEverything())
    tuning = _tuning(tmp_path, objective)
    tune.optimize(study, tuning, 1)
    trial = study.trials[0]
    assert trial.state == TrialState.PRUNED
    assert list(trial.intermediate_values) == [0]
    paths = RunPaths.of(Path(trial.user_attrs["runs"]), "fig11", "dqn", "fig9c", 0)
    assert not paths.train_done.exists()  # an unfinished run, never mistaken for a result
    assert [step for step, _ in paths.checkpoints()] == [1000]


def test_the_median_pruner_waits_until_learning_starts() -> None:
    experiment = load_experiment("fig11")
    config = resolve_run(experiment, "dqn", "fig9c", 0, "quick", load_profile("quick"),
                         load_hyperparams(), {"timesteps": 20000, "learning_starts": 1000},
                         reading="paper")
    assert config.checkpoint_every == 1000
    assert tune.warmup_steps(config) == 1
    assert tune.checkpoints_per_seed(config) == 20


@pytest.mark.parametrize(("storage", "expected"), [
    ("results.csv", "expected an RDB URL"),
    ("nosuchdialect://x/y", "nosuchdialect"),
])
def test_a_bad_storage_is_a_clear_error(storage: str, expected: str) -> None:
    with pytest.raises(ConfigError, match=expected):
        tune.open_storage(storage)


def test_file_paths_select_sqlite_and_journal_storages(tmp_path: Path) -> None:
    assert isinstance(tune.open_storage(str(tmp_path / "a.db")), optuna.storages.RDBStorage)
    assert isinstance(tune.open_storage(str(tmp_path / "a.log")),
                      optuna.storages.JournalStorage)
    assert "secret" not in tune.redacted("postgresql://user:secret@localhost/db")
