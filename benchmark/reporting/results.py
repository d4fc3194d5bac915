"""Every stored run under a runs root, read back as pandas tables.

``load_results(runs_root)`` walks ``<runs_root>/<experiment>/<algo>/<scenario>/seed_<N>/``
(see ``benchmark.experiments.runs``) and returns a ``Results`` with:

- ``runs``: one row per run directory, finished or not: experiment (``<experiment>.<variant>``
  for a run of an experiment's variant), algo, scenario, seed, reading (``paper`` for the
  shipped configs), path, trained (``train_done.json`` present), evaluated
  (``eval_done.json`` present),
  profile, train_wall_s, train_timesteps, train_episodes, finished_utc, n_evaluations,
  the training time split (gradient_s, env_s, checkpoint_s, other_s), eval_wall_s,
  n_checkpoints and n_opponents (evaluation opponents of the run's config).
- ``episodes``: every ``episodes.csv`` row of the trained runs, plus experiment, algo,
  scenario, seed.
- ``evaluations``: one row per (evaluated checkpoint, opponent) of the evaluated runs:
  experiment, algo, scenario, seed, timesteps, episodes, opponent, wins, losses, draws,
  rounds, win_rate (wins / rounds), hits_red, hits_blue, mean_kill_time_s (NaN when no
  round was won by a kill), mean_length, crashes_red, kills_red (rounds red won by a kill).
- ``manifest``: ``<runs_root>/manifest.json`` as a dict (empty when absent).

Unfinished runs are listed in ``runs`` but their partial data is left out: ``episodes``
holds only runs with ``train_done.json``, ``evaluations`` only runs with
``eval_done.json``, so that a figure never mixes a run cut short with finished ones.

Schema of ``manifest.json`` (written by ``bench reproduce``; every key optional here)::

    {
      "profile": "paper",                   # profile name the runs were made with
      "seeds": [0, 1, 2, 3, 4],             # seeds of every experiment
      "experiments": ["fig10", "fig11", "fig12"],
      "command": "bench reproduce fig10 fig11 fig12 --profile paper --seeds 0 1 2 3 4",
      "wall_s": 12345.6,                    # wall time of the whole reproduction
      "machine": {"cpu": "...", "cores": 16, "gpu": "..." | null, "platform": "..."},
      "started_utc": "2026-01-01T00:00:00Z",
      "finished_utc": "2026-01-01T03:25:45Z",
      "jobs": 2, "runs": {...}, "invocations": [...]   # bookkeeping, not read here
    }

``machine`` may also be a plain string; any other keys in it are shown as they are.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from benchmark.experiments.configs import (
    ALGORITHM_ORDER,
    PAPER_READING,
    ConfigError,
    reading_label,
)
from benchmark.experiments.runs import EPISODE_COLUMNS, RunPaths, read_json
from envs.experts import EXPERT_NAMES

ALGOS: tuple[str, ...] = ALGORITHM_ORDER
"""The algorithms in the paper's order."""
DISPLAY_NAMES: dict[str, str] = {
    "dqn": "DQN", "ddqn": "DDQN", "dueling_dqn": "Dueling DQN", "lstm_dqn": "LSTM-DQN",
    "lstm_dqn_her": "LSTM-DQN-HER",
}
OPPONENTS: tuple[str, ...] = EXPERT_NAMES

KEYS: tuple[str, ...] = ("experiment", "algo", "scenario", "seed")
# The split of a run's training wall time recorded in ``train_done.json``.
TIMING_KEYS: tuple[str, ...] = ("gradient_s", "env_s", "checkpoint_s", "other_s")
RUN_COLUMNS: tuple[str, ...] = (*KEYS, "reading", "path", "trained", "evaluated", "profile",
                                "train_wall_s", "train_timesteps", "train_episodes",
                                "finished_utc", "n_evaluations", *TIMING_KEYS,
                                "eval_wall_s", "n_checkpoints", "n_opponents")
EVALUATION_COLUMNS: tuple[str, ...] = (
    *KEYS, "timesteps", "episodes", "opponent", "wins", "losses", "draws", "rounds",
    "win_rate", "hits_red", "hits_blue", "mean_kill_time_s", "mean_length", "crashes_red",
    "kills_red",
)
_SEED_DIR = re.compile(r"^seed_(-?\d+)$")


def display_name(algo: str) -> str:
    """The paper's name of an algorithm (``lstm_dqn_her`` -> ``LSTM-DQN-HER``)."""
    return DISPLAY_NAMES.get(algo, algo)


@dataclass
class Results:
    """The stored runs of one runs root (see the module docstring for the columns)."""

    runs: pd.DataFrame
    episodes: pd.DataFrame
    evaluations: pd.DataFrame
    manifest: dict[str, Any] = field(default_factory=dict)

    def episodes_of(self, experiment: str, scenario: str | None = None,
                    algo: str | None = None) -> pd.DataFrame:
        """The episode rows of one experiment, optionally one scenario and algorithm."""
        return _select(self.episodes, experiment, scenario, algo)

    def evaluations_of(self, experiment: str, scenario: str | None = None,
                       algo: str | None = None, opponent: str | None = None) -> pd.DataFrame:
        """The evaluation rows of one experiment, optionally narrowed further."""
        frame = _select(self.evaluations, experiment, scenario, algo)
        if opponent is not None:
            frame = frame[frame["opponent"] == opponent]
        return frame


def _select(frame: pd.DataFrame, experiment: str, scenario: str | None,
            algo: str | None) -> pd.DataFrame:
    mask = frame["experiment"] == experiment
    if scenario is not None:
        mask &= frame["scenario"] == scenario
    if algo is not None:
        mask &= frame["algo"] == algo
    return frame[mask]


def _run_dirs(root: Path) -> list[Path]:
    """Every ``<experiment>/<algo>/<scenario>/seed_<N>`` directory, in a fixed order."""
    found = [path for path in root.glob("*/*/*/seed_*")
             if path.is_dir() and _SEED_DIR.match(path.name)]
    return sorted(found, key=lambda p: (*p.parts[-4:-1], int(_SEED_DIR.match(p.name)[1])))


def _identity(path: Path, reading: str | None = None) -> dict[str, Any]:
    """experiment, algo, scenario, seed, reading of a run: from its config, else from its
    path. Read for one ``reading``, a run under that reading's rules and no others is shown
    under its posture's name (``fig9a``, not ``fig9a-<digest>``); one with a rule flipped
    beyond the reading keeps its label, so that it never joins the reading's rows."""
    experiment, algo, scenario = path.parts[-4:-1]
    identity: dict[str, Any] = {"experiment": experiment, "algo": algo, "scenario": scenario,
                                "seed": int(_SEED_DIR.match(path.name)[1]), "profile": None,
                                "reading": PAPER_READING, "n_opponents": 0}
    config_path = path / "config.json"
    if config_path.is_file():
        config = read_json(config_path)
        identity["n_opponents"] = len((config.get("evaluation") or {}).get("opponents", []))
        for key in (*KEYS, "profile", "reading"):
            if config.get(key) is not None:
                identity[key] = config[key]
        if reading is not None and config.get("game"):
            name = config["game"]["scenario"]["name"]
            try:
                own = reading_label(identity["reading"], name)
            except ConfigError:  # a reading no longer in readings.yaml: keep the label
                own = None
            if identity["scenario"] == own:
                identity["scenario"] = name
        if config.get("variant"):  # the runs of a variant are an experiment of their own
            identity["experiment"] = f"{identity['experiment']}.{config['variant']}"
        identity["seed"] = int(identity["seed"])
    return identity


def _evaluation_rows(identity: dict[str, Any], evaluation: dict[str, Any]) -> list[dict]:
    rows = []
    default_rounds = evaluation.get("rounds")
    for opponent, score in evaluation.get("opponents", {}).items():
        wins, losses, draws = (int(score.get(k, 0)) for k in ("wins", "losses", "draws"))
        rounds = int(default_rounds) if default_rounds is not None else wins + losses + draws
        kill_times = score.get("kill_times_s") or []
        rows.append({
            **{key: identity[key] for key in KEYS},
            "timesteps": int(evaluation["timesteps"]),
            "episodes": int(evaluation.get("episodes", 0)),
            "opponent": opponent, "wins": wins, "losses": losses, "draws": draws,
            "rounds": rounds, "win_rate": wins / rounds if rounds else math.nan,
            "hits_red": int(score.get("hits_red", 0)), "hits_blue": int(score.get("hits_blue", 0)),
            "mean_kill_time_s": float(np.mean(kill_times)) if kill_times else math.nan,
            "mean_length": float(score.get("mean_length", math.nan)),
            "crashes_red": int(score.get("crashes_red", 0)),
            "kills_red": len(kill_times),
        })
    return rows


def _merged_run_dirs(roots: Sequence[Path]) -> list[Path]:
    """One directory per run over several roots: a run stored in more than one (results
    exported from another machine, say) is read from the first root where it is finished,
    else from the first that holds it."""
    chosen: dict[tuple[str, ...], Path] = {}
    for root in roots:
        for path in _run_dirs(root) if root.is_dir() else []:
            key = path.parts[-4:]
            if key not in chosen or (not RunPaths(chosen[key]).finished
                                     and RunPaths(path).finished):
                chosen[key] = path
    return sorted(chosen.values(), key=lambda p: (*p.parts[-4:-1],
                                                  int(_SEED_DIR.match(p.name)[1])))


def runs_roots(value: Path | str | Sequence[Path | str]) -> list[Path]:
    """``value`` as a list of runs roots (one path or several)."""
    if isinstance(value, (str, Path)):
        return [Path(value)]
    return [Path(v) for v in value]


def load_results(runs_root: Path | str | Sequence[Path | str],
                 reading: str | None = None) -> Results:
    """Read every run under one runs root or several (runs trained here beside results
    committed from elsewhere, ``bench export``); a missing root gives empty tables. The
    manifest is the first root's that has one.

    ``reading`` keeps only the runs trained under that reading (readings.yaml), each under
    its posture's own name, so that the figures of one reading read as the paper's."""
    roots = runs_roots(runs_root)
    runs, episode_frames, evaluation_rows = [], [], []
    for path in _merged_run_dirs(roots):
        paths = RunPaths(path)
        identity = _identity(path, reading)
        if reading is not None and identity["reading"] != reading:
            continue
        done = read_json(paths.train_done) if paths.train_done.is_file() else None
        evaluated = paths.eval_done.is_file()
        evaluations = paths.evaluations() if evaluated else []
        runs.append({
            **identity, "path": str(path), "trained": done is not None, "evaluated": evaluated,
            "train_wall_s": float(done["wall_s"]) if done and "wall_s" in done else math.nan,
            "train_timesteps": done.get("timesteps") if done else None,
            "train_episodes": done.get("episodes") if done else None,
            "finished_utc": done.get("finished_utc") if done else None,
            "n_evaluations": len(evaluations),
            **{key: float(done[key]) if done and key in done else math.nan
               for key in TIMING_KEYS},
            "eval_wall_s": (float(read_json(paths.eval_done).get("wall_s", 0.0)) if evaluated
                            else math.nan),
            "n_checkpoints": len(paths.checkpoints()),
            "n_opponents": identity.pop("n_opponents"),
        })
        if done is not None and paths.episodes_csv.is_file():
            frame = pd.read_csv(paths.episodes_csv)
            if not frame.empty:
                for key in KEYS:
                    frame.insert(KEYS.index(key), key, identity[key])
                episode_frames.append(frame)
        for evaluation in evaluations:
            evaluation_rows.extend(_evaluation_rows(identity, evaluation))
    episodes = (pd.concat(episode_frames, ignore_index=True) if episode_frames
                else pd.DataFrame(columns=[*KEYS, *EPISODE_COLUMNS]))
    evaluations = pd.DataFrame(evaluation_rows, columns=list(EVALUATION_COLUMNS))
    manifests = [root / "manifest.json" for root in roots if (root / "manifest.json").is_file()]
    manifest = read_json(manifests[0]) if manifests else {}
    return Results(runs=pd.DataFrame(runs, columns=list(RUN_COLUMNS)), episodes=episodes,
                   evaluations=evaluations, manifest=manifest)
