"""Evaluation: deterministic rounds of trained checkpoints against the experts.

Every checkpoint plays ``rounds`` rounds (epsilon = 0, docs/reading.md §9) against each
opponent. All rounds against one opponent are stepped together in the native vector env, round ``i``
seeded ``seed + i``: the seed a single ``TZSG3D-v0`` env gets from ``reset(seed=seed + i)``,
so every checkpoint of every run meets the same rounds (common random numbers) and any
round can be replayed alone. Each round is played once: the vector env's autoreset is
disabled, so a round that has ended costs no more physics while the others fly on, and
stepping stops when every round has ended.

    bench evaluate runs/fig11/dqn/fig9c/seed_0                # every checkpoint, resumable
    bench evaluate runs/.../checkpoints/step_0005000.zip --opponents all --rounds 20
    bench evaluate runs/fig11/dqn/fig9c/seed_0 --json results.json

A run directory is evaluated checkpoint by checkpoint; each result goes to
``eval/step_K.json`` as soon as it is done and checkpoints that already have one are
skipped, so a killed evaluation resumes where it stopped. ``eval_done.json`` is written
once every checkpoint of a finished run (``train_done.json``) has its result.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from benchmark.experiments.configs import RunConfig, parse_overrides
from benchmark.experiments.game import game_from_config, resolve_game, with_overrides
from benchmark.experiments.runs import (
    RunPaths,
    checkpoint_timesteps,
    is_recurrent,
    load_model,
    make_vector_env,
    read_json,
    step_name,
    write_json_atomic,
)
from envs.experts import EXPERT_NAMES

DEFAULT_OPPONENTS: tuple[str, ...] = ("expert",)
DEFAULT_ROUNDS = 100
DEFAULT_SEED = 0
Progress = Callable[[int, int], None]


@dataclass
class RoundResults:
    """Per-round results of one batch (red's point of view), each round at its first end."""

    outcome: np.ndarray  # (N,) "win" | "loss" | "draw"
    end_reason: np.ndarray  # (N,) names of envs.outcomes.END_REASONS
    length: np.ndarray  # (N,) decisions played
    time_s: np.ndarray  # (N,) game time at the end
    hits: np.ndarray  # (N, 2) hits scored by red, blue

    def summary(self) -> dict[str, Any]:
        """The per-opponent entry of an evaluation file (schema of ``eval/step_K.json``).

        ``crashes_red`` counts the rounds in which red went below the hard deck: lost by a
        crash, or drawn because both crashed on the same step.
        """
        win = self.outcome == "win"
        kill_win = win & (self.end_reason == "kill")
        red_crash = ((self.outcome == "loss") & (self.end_reason == "crash")) | (
            self.end_reason == "both_crashed"
        )
        return {
            "wins": int(win.sum()),
            "losses": int((self.outcome == "loss").sum()),
            "draws": int((self.outcome == "draw").sum()),
            "hits_red": int(self.hits[:, 0].sum()),
            "hits_blue": int(self.hits[:, 1].sum()),
            "kill_times_s": [float(t) for t in self.time_s[kill_win]],
            "mean_length": float(self.length.mean()),
            "crashes_red": int(red_crash.sum()),
        }


def resolve_opponents(names: Sequence[str] | str | None) -> list[str]:
    """Opponent names checked against the experts; ``"all"`` expands to every expert."""
    if names is None:
        return list(DEFAULT_OPPONENTS)
    if isinstance(names, str):
        names = [names]
    resolved: list[str] = []
    for name in names:
        chosen = list(EXPERT_NAMES) if name == "all" else [name]
        for opponent in chosen:
            if opponent not in EXPERT_NAMES:
                raise ValueError(
                    f"unknown opponent {opponent!r}; allowed: all, {', '.join(EXPERT_NAMES)}"
                )
            if opponent not in resolved:
                resolved.append(opponent)
    if not resolved:
        raise ValueError(f"no opponent given; allowed: all, {', '.join(EXPERT_NAMES)}")
    return resolved


def play_rounds(
    model: Any, config: RunConfig, opponent: str, rounds: int = DEFAULT_ROUNDS,
    seed: int = DEFAULT_SEED, autoreset: bool = False,
) -> RoundResults:
    """``rounds`` deterministic rounds of ``model`` against ``opponent``, stepped together.

    Recurrent models carry their hidden state across decisions, starting from zero
    (``episode_start`` True at the first step only: each round is played once). Rounds
    start from the scenario's own posture, even for a run trained from randomized ones.
    ``autoreset=True`` lets ended rounds restart and fly on unused, as evaluation did
    before: the same results at more cost (``bench perf train`` times both).
    """
    if int(rounds) < 1:
        raise ValueError(f"rounds must be >= 1, got {rounds}")
    n = int(rounds)
    env = make_vector_env(config, n, opponent, fixed_posture=True, autoreset=autoreset)
    try:
        observation, _ = env.reset(seed=int(seed))
        recurrent = is_recurrent(model)
        state: Any = None
        episode_start = np.ones(n, dtype=bool)
        active = np.ones(n, dtype=bool)
        outcome = np.full(n, "draw", dtype=object)
        end_reason = np.full(n, "ongoing", dtype=object)
        length = np.zeros(n, dtype=np.int64)
        time_s = np.zeros(n, dtype=np.float64)
        hits = np.zeros((n, 2), dtype=np.int64)
        while active.any():
            if recurrent:
                actions, state = model.predict(observation, state=state,
                                               episode_start=episode_start, deterministic=True)
                episode_start = np.zeros(n, dtype=bool)
            else:
                actions, _ = model.predict(observation, deterministic=True)
            observation, _, terminated, truncated, info = env.step(actions)
            length[active] += 1
            hits[active] += np.asarray(info["hits"], dtype=np.int64)[active]
            ended = active & (np.asarray(terminated) | np.asarray(truncated))
            outcome[ended] = np.asarray(info["outcome"])[ended]
            end_reason[ended] = np.asarray(info["end_reason"])[ended]
            time_s[ended] = np.asarray(info["time_s"])[ended]
            active &= ~ended
    finally:
        env.close()
    return RoundResults(outcome.astype(str), end_reason.astype(str), length, time_s, hits)


def evaluate_model(
    model: Any, config: RunConfig, opponents: Sequence[str] | str | None,
    rounds: int = DEFAULT_ROUNDS, seed: int = DEFAULT_SEED,
) -> dict[str, dict[str, Any]]:
    """Per opponent: wins, losses, draws, hits, kill times, mean length, red's crashes."""
    return {
        opponent: play_rounds(model, config, opponent, rounds, seed).summary()
        for opponent in resolve_opponents(opponents)
    }


def evaluation_settings(
    config: RunConfig, opponents: Sequence[str] | str | None = None,
    rounds: int | None = None, seed: int | None = None,
) -> tuple[list[str], int, int]:
    """Opponents, rounds and seed: the arguments given, else the run's ``evaluation`` section."""
    section = config.evaluation
    chosen = resolve_opponents(opponents if opponents is not None else section.opponents)
    n = int(rounds if rounds is not None else section.rounds)
    if n < 1:
        raise ValueError(f"rounds must be >= 1, got {n}")
    s = int(seed if seed is not None else section.seed)
    if s < 0:
        raise ValueError(f"seed must be >= 0, got {s}")
    return chosen, n, s


def _load(run: RunPaths, checkpoint: Path, network: str) -> Any:
    """The checkpoint's model acting with ``network``, with torch left at the thread count
    configured before."""

    threads = torch.get_num_threads()
    model = load_model(run, checkpoint, network=network)
    if torch.get_num_threads() != threads:
        torch.set_num_threads(threads)
    return model


def other_game(config: RunConfig, overrides: Sequence[str]) -> dict[str, Any] | None:
    """The stored ``game`` of a run config with ``--set`` game-rule overrides applied, or
    None when there are none; a bad key or value raises ValueError naming it."""
    if not overrides:
        return None

    parsed = parse_overrides(overrides)
    base = (game_from_config(config.game) if config.game is not None
            else resolve_game(config.scenario))
    return with_overrides(base, parsed).as_config()


def evaluate_checkpoint(
    run: RunPaths, checkpoint: Path | str, opponents: Sequence[str] | str | None = None,
    rounds: int | None = None, seed: int | None = None, game: dict[str, Any] | None = None,
    network: str | None = None,
) -> dict[str, Any]:
    """The evaluation record of one checkpoint (not written; see :func:`evaluate_run`).

    ``game`` (a run config's ``game`` section) plays it under other rules than the run's
    own; the record then names that game's label under ``scenario``. ``network`` (None:
    the run's ``evaluation.network``) is the Q-network that acts; a record of the target
    network says so under ``network`` (one of the online network, as every record stored
    before the choice existed, does not)."""
    config = run.load_config()
    network = network or config.evaluation.acting_network
    if game is not None:

        config = config.model_copy(update={"game": game,
                                           "scenario": game_from_config(game).label()})
    chosen, n, s = evaluation_settings(config, opponents, rounds, seed)
    path = Path(checkpoint)
    timesteps = checkpoint_timesteps(path)
    meta = run.checkpoint_meta(timesteps)
    episodes = int(read_json(meta)["episodes"]) if meta.exists() else None
    model = _load(run, path, network)
    record = {
        "checkpoint": step_name(timesteps),
        "timesteps": timesteps,
        "episodes": episodes,
        "rounds": n,
        "seed": s,
        "opponents": evaluate_model(model, config, chosen, n, s),
        **({} if network == "online" else {"network": network}),
    }
    return record if game is None else {**record, "scenario": config.scenario}


def selection_key(record: dict[str, Any], opponent: str = "expert") -> tuple[int, ...] | None:
    """How good a checkpoint's evaluation is against ``opponent``: most wins, then fewer
    losses, then more training (None when it did not play that opponent)."""
    result = record.get("opponents", {}).get(opponent)
    if result is None:
        return None
    return (int(result["wins"]), -int(result["losses"]), int(record["timesteps"]))


def evaluate_run(
    run: RunPaths, opponents: Sequence[str] | str | None = None, rounds: int | None = None,
    seed: int | None = None, progress: Progress | None = None,
) -> list[dict[str, Any]]:
    """Evaluate every checkpoint of ``run`` that has no ``eval/step_K.json`` for these settings.

    A stored result made with other opponents, rounds, seed or acting network (the run's
    ``evaluation.network``) does not count: it is evaluated again and replaced, so
    ``eval/`` never mixes settings between checkpoints.

    Each result is written atomically as soon as it is done, so a kill loses at most the
    checkpoint in hand. Returns the records of every checkpoint in step order (the stored
    ones read back). ``eval_done.json`` (``wall_s`` of this call, ``checkpoints`` = how many
    have a result) is written only for a finished run, as checkpoints may still come, and
    is left as it is when this call had nothing left to evaluate.
    """
    started = time.perf_counter()
    config = run.load_config()
    chosen, n, s = evaluation_settings(config, opponents, rounds, seed)
    network = config.evaluation.acting_network
    checkpoints = run.checkpoints()
    if run.eval_dir.is_dir():  # checkpoints pruned after their evaluation count as done
        on_disk = {step for step, _ in checkpoints}
        for path in sorted(run.eval_dir.glob("step_*.json")):
            step = checkpoint_timesteps(path)
            if step not in on_disk and _same_settings(read_json(path), chosen, n, s, network):
                checkpoints.append((step, None))
        checkpoints.sort(key=lambda item: item[0])
    records: list[dict[str, Any]] = []
    if progress is not None:
        progress(0, len(checkpoints))
    evaluated = 0
    for done, (timesteps, path) in enumerate(checkpoints, start=1):
        target = run.evaluation(timesteps)
        stored = read_json(target) if target.exists() else None
        if stored is not None and (path is None
                                   or _same_settings(stored, chosen, n, s, network)):
            records.append(stored)
        else:
            record = evaluate_checkpoint(run, path, chosen, n, s)
            write_json_atomic(target, record)
            records.append(record)
            evaluated += 1
        if progress is not None:
            progress(done, len(checkpoints))
    if run.train_done.exists() and (evaluated or not run.eval_done.exists()):
        # checkpoints evaluated while training (keep_checkpoints) count in its wall time
        during = float(read_json(run.train_done).get("eval_s", 0.0))
        write_json_atomic(run.eval_done, {"wall_s": time.perf_counter() - started + during,
                                          "checkpoints": len(records)})
    return records


def _same_settings(record: dict[str, Any], opponents: list[str], rounds: int, seed: int,
                   network: str) -> bool:
    return (list(record.get("opponents", {})) == list(opponents)
            and record.get("rounds") == rounds and record.get("seed") == seed
            and record.get("network", "online") == network)


