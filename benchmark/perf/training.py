"""Training and evaluation cost per decision, old settings against new (``bench perf train``).

For each algorithm the same reading is trained twice in this process, one setting after the
other: collecting from one round at a time (the Table-3 replay ratio) and from ``n_envs``
rounds at once (SB3 steps them together; ``train_freq`` then counts steps of the vector env,
so the replay ratio falls by ``n_envs``, a hyperparameter whose learning curves
reports/ablations.md measures). Each last model then plays ``--rounds`` rounds against
the expert the way evaluation used to (ended rounds restart and fly on, unused) and the way
it does now (each round once), fastest of two interleaved plays each; both give the same
record. From these costs the ``paper``
profile (Figs. 10 and 11) is projected for both settings, as ``bench perf reproduce``
projects it from a profile's runs.

Short runs play weak agents whose rounds end early, which makes evaluation cheap: the
evaluation rows are a ratio first, and the projection a lower bound of its evaluation part.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

import pandas as pd

from benchmark.experiments.configs import (
    ALGORITHM_ORDER,
    load_experiment,
    load_hyperparams,
    load_profile,
    resolve_run,
)
from benchmark.experiments.evaluation import play_rounds
from benchmark.experiments.runs import RunPaths, load_model
from benchmark.experiments.training import train_run
from benchmark.perf.reproduce import paper_runs_per_algorithm, project_paper

RECURRENT = ("lstm_dqn", "lstm_dqn_her")


def settings_label(n_envs: int) -> str:
    return "1 env (Table 3)" if n_envs == 1 else f"{n_envs} envs"


def train_once(algo: str, decisions: int, n_envs: int, variant: str, seed: int,
               root: Path) -> tuple[dict[str, Any], RunPaths]:
    """Train ``decisions`` of ``algo`` under the ablation ``variant``; its train_done record."""
    experiment = load_experiment("ablations")
    overrides: dict[str, Any] = {"timesteps": decisions, "checkpoint_every": decisions,
                                 "keep_checkpoints": None, "n_envs": None}
    if n_envs > 1:
        overrides["n_envs"] = n_envs
    config = resolve_run(experiment, algo, experiment.scenarios[0], seed, "ablation",
                         load_profile("ablation"), load_hyperparams(), overrides, variant)
    paths = RunPaths.of_config(root / f"n{n_envs}", config)
    return train_run(config, paths), paths


def time_evaluation(paths: RunPaths, timesteps: int, rounds: int,
                    repeats: int = 2) -> dict[str, float]:
    """Seconds of ``rounds`` rounds against the expert, restarting ended rounds and not:
    the fastest of ``repeats`` interleaved plays each, after a warm-up play."""
    config = paths.load_config()
    model = load_model(paths, paths.checkpoint(timesteps), device="cpu")
    play_rounds(model, config, "expert", rounds)  # compiled kernels loaded, caches warm
    seconds = {"autoreset": float("inf"), "once": float("inf")}
    summaries = {}
    for _ in range(repeats):
        for autoreset, key in ((True, "autoreset"), (False, "once")):
            start = time.perf_counter()
            played = play_rounds(model, config, "expert", rounds, autoreset=autoreset)
            seconds[key] = min(seconds[key], time.perf_counter() - start)
            summaries[key] = played.summary()
    if summaries["autoreset"] != summaries["once"]:
        raise AssertionError("evaluation played once gave other rounds than with autoreset")
    return seconds


def measure(algorithms: list[str], decisions: int, recurrent_decisions: int, n_envs: int,
            variant: str, rounds: int, seed: int) -> pd.DataFrame:
    """One row per algorithm and setting: training ms per decision (and its parts) and
    evaluation seconds per checkpoint and opponent."""
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-perf-train-") as tmp:
        for algo in algorithms:
            budget = recurrent_decisions if algo in RECURRENT else decisions
            for envs in (1, n_envs):
                done, paths = train_once(algo, budget, envs, variant, seed, Path(tmp) / algo)
                evaluation = time_evaluation(paths, budget, rounds)
                rows.append({
                    "algo": algo, "setting": settings_label(envs), "n_envs": envs,
                    "decisions": budget,
                    "train_ms_per_decision": 1e3 * done["wall_s"] / budget,
                    "gradient_ms_per_decision": 1e3 * done["gradient_s"] / budget,
                    "other_ms_per_decision": 1e3 * (done["other_s"] + done["env_s"]) / budget,
                    "eval_s_autoreset": evaluation["autoreset"],
                    "eval_s_once": evaluation["once"],
                })
    return pd.DataFrame(rows)


def projections(measured: pd.DataFrame) -> pd.DataFrame:
    """The paper profile's core-hours per algorithm, old settings (one env, evaluation with
    autoreset) against new (``n_envs``, each round once).

    An evaluation's cost depends on how long the agent's rounds last, not on how it was
    trained: both projections take the algorithm's two models' mean time per checkpoint
    and opponent, with autoreset (old) and each round once (new)."""
    paper = load_profile("paper")
    runs_per_algo, paper_steps, every = paper_runs_per_algorithm(paper)
    rows = []
    for (algo, n_envs), group in measured.groupby(["algo", "n_envs"], sort=False):
        old = n_envs == 1
        both = measured[measured["algo"] == algo]
        costs = pd.DataFrame({
            "algo": group["algo"], "train_s": group["train_ms_per_decision"] * group[
                "decisions"] / 1e3, "timesteps": group["decisions"], "checkpoints": 1,
            "opponents": 1,
            "eval_s": both["eval_s_autoreset" if old else "eval_s_once"].mean()})
        table = project_paper(costs, paper_steps, runs_per_algo, every, jobs=1)
        row = {**table.iloc[0].to_dict(), "n_envs": n_envs}
        row["setting"] = ("1 env, evaluation with autoreset" if old
                          else f"{n_envs} envs, each round once")
        rows.append(row)
    return pd.DataFrame(rows)


def ordered(algorithms: list[str] | None) -> list[str]:
    chosen = algorithms or list(ALGORITHM_ORDER)
    return [a for a in ALGORITHM_ORDER if a in chosen]


__all__ = ["measure", "ordered", "projections", "settings_label", "train_once"]
