"""How much a goal-conditioned recurrent agent's values and greedy actions depend on its goal.

Hindsight relabelling trains ``Q(s, a, g)`` on goals a replayed sequence achieved later in
its own episode. When the goal's reward is small next to the game's (here a bonus of 1
against r0 = 100), such a goal changes the targets little but tells the network how the
episode went on; a network that uses it answers "what is this worth, given how it ends"
rather than "what is this worth". The probe measures that use: it plays rounds with the
real goal, then at chosen decisions of each round replays the round's observations so far
from the zero state with the desired goal replaced by each of ``n_goals`` postures achieved
in those rounds (what relabelling feeds the network) and by the real goal, and compares:

- goal spread: per probed state, the standard deviation over goals of the state's value
  (the greedy Q, or the maximin value of the joint-action game with the minimax head);
- state spread: the standard deviation over probed states of the value under the real
  goal, the scale the goal's effect is read against;
- greedy agreement: per probed state, the share of the goals under which the greedy action
  is the one the real goal gives.

A network that ignores its goal input has goal spread 0 and agreement 1. Beside the probe,
the report reads from each run's tensorboard log how often the replayed sequences reached
their goal, per goal source (``her/*``, logged by LSTM-DQN-HER's training).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from algos.minimax import solve_matrix_games
from benchmark.experiments.runs import RunPaths, make_vector_env
from benchmark.matches.probe_runs import (
    ProbedRun,
    interval_cell,
    last_checkpoint,
    probe_groups,
    rounds_played,
)
from benchmark.reporting.report_file import markdown_table

GOAL_ENV = "TZSG3D-Goal-v0"
PROBE_DECISIONS: tuple[int, ...] = (10, 30, 60)
PROBE_GOALS = 64
PROBE_ROUNDS = 10
PROBE_OPPONENT = "expert"
# Goal sources of the HER buffer's statistics (``her/<source>_goal_reached``), as reported.
REPLAY_SOURCES: tuple[tuple[str, str], ...] = (
    ("same_episode", "same-episode goals reached"),
    ("buffer", "buffer goals reached"),
    ("original", "real goal reached"),
)


@dataclass(frozen=True)
class GoalProbe:
    """What one agent's values and greedy actions do when only the goal input changes."""

    states: int
    goal_spread: float
    state_spread: float
    greedy_agreement: float


def state_values(policy: Any, q: th.Tensor) -> tuple[np.ndarray, np.ndarray]:
    """Per row of Q-values ``[B, outputs]``: the state's value and the greedy action."""
    if policy.minimax:
        if policy.best_responds:
            value = policy.expected_q(q).max(dim=-1).values
        else:
            value, _ = solve_matrix_games(policy.joint_q(q))
        return value.numpy(), policy.select_actions(q, deterministic=True).numpy()
    own = policy.own_q(q)
    return own.max(dim=-1).values.numpy(), own.argmax(dim=-1).numpy()


def play_with_real_goal(model: Any, env: Any, rounds: int, steps: int,
                        seed: int) -> tuple[list[dict[str, np.ndarray]], np.ndarray]:
    """The observations of the first ``steps`` decisions of ``rounds`` greedy rounds, and
    each round's number of decisions (capped at ``steps``)."""
    observation, _ = env.reset(seed=int(seed))
    history: list[dict[str, np.ndarray]] = []
    state: Any = None
    episode_start = np.ones(rounds, dtype=bool)
    active = np.ones(rounds, dtype=bool)
    length = np.zeros(rounds, dtype=np.int64)
    while active.any() and len(history) < steps:
        history.append({key: np.array(value) for key, value in observation.items()})
        actions, state = model.predict(observation, state=state, episode_start=episode_start,
                                       deterministic=True)
        episode_start = np.zeros(rounds, dtype=bool)
        observation, _, terminated, truncated, _ = env.step(actions)
        length[active] += 1
        active &= ~(np.asarray(terminated) | np.asarray(truncated))
    return history, length


def probe_goals(model: Any, make_env: Callable[[int], Any], rounds: int = PROBE_ROUNDS,
                decisions: Sequence[int] = PROBE_DECISIONS, n_goals: int = PROBE_GOALS,
                seed: int = 0) -> GoalProbe:
    """Probe a recurrent goal-conditioned ``model`` (see the module docstring).

    ``make_env(n)`` gives ``n`` rounds of the agent's goal env stepped together, each played
    once; rounds are seeded from ``seed`` and the goals drawn with it. Decision ``t`` of a
    round is probed when the round was still running at it."""
    if rounds < 1 or n_goals < 1 or not decisions or min(decisions) < 0:
        raise ValueError(f"rounds ({rounds}) and n_goals ({n_goals}) must be >= 1 and "
                         f"decisions ({list(decisions)}) non-empty and >= 0")
    env = make_env(rounds)
    try:
        history, length = play_with_real_goal(model, env, rounds, max(decisions) + 1, seed)
    finally:
        env.close()
    seen = np.concatenate([step["achieved_goal"][length > t] for t, step in enumerate(history)])
    rng = np.random.default_rng(seed)
    drawn = seen[rng.choice(len(seen), size=n_goals, replace=len(seen) < n_goals)]
    real = history[0]["desired_goal"][0]
    goals = np.vstack([real[None], drawn]).astype(np.float32)  # row 0: the real goal
    policy = model.policy
    goal_spreads, agreements, real_values = [], [], []
    for r in range(rounds):
        probed = [t for t in decisions if length[r] > t]
        if not probed:
            continue
        # One unroll from the zero state per round and goal: its output at step t is that
        # of the observations up to t alone (the network is causal).
        batch = {key: np.repeat(np.stack([step[key][r] for step in history[: max(probed) + 1]])
                                [None], len(goals), axis=0) for key in history[0]}
        batch["desired_goal"][:] = goals[:, None, :]
        with th.no_grad():
            features = policy.features({k: th.as_tensor(v, device=policy.device)
                                        for k, v in batch.items()}, 2)
            q, _ = policy.q_net(features)
        for t in probed:
            values, actions = state_values(policy, q[:, t].cpu())
            goal_spreads.append(float(values.std()))
            agreements.append(float(np.mean(actions[1:] == actions[0])))
            real_values.append(float(values[0]))
    if not goal_spreads:
        raise ValueError(f"no round lasted past decision {min(decisions)}: nothing to probe")
    return GoalProbe(len(goal_spreads), float(np.mean(goal_spreads)),
                     float(np.std(real_values)), float(np.mean(agreements)))


def probe_run(run: RunPaths, rounds: int = PROBE_ROUNDS, seed: int = 0,
              opponent: str = PROBE_OPPONENT) -> tuple[int, GoalProbe]:
    """The run's last checkpoint on disk and its probe, in the game it learned, from the
    scenario's own posture against ``opponent``."""
    config = run.load_config()
    if config.env_id != GOAL_ENV:
        raise ValueError(f"{run.root}: trained on {config.env_id}, not {GOAL_ENV}: no goal input")
    timesteps, model = last_checkpoint(run)

    def make_env(n: int) -> Any:
        return make_vector_env(config, n, opponent, fixed_posture=True, autoreset=False)

    return timesteps, probe_goals(model, make_env, rounds=rounds, seed=seed)


def replayed_goals_reached(run: RunPaths) -> dict[str, float]:
    """Per goal source, the mean over training of the share of replayed sequences that
    reached their goal, from the run's tensorboard log (empty when it logged none)."""
    if not run.tb_dir.is_dir():
        return {}
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    events = EventAccumulator(str(run.tb_dir), size_guidance={"scalars": 0})
    events.Reload()
    tags = set(events.Tags().get("scalars", []))
    return {source: float(np.mean([e.value for e in events.Scalars(tag)]))
            for source, _ in REPLAY_SOURCES
            if (tag := f"her/{source}_goal_reached") in tags}


def build_goal_probe_report(runs_root: Path | str, groups: list[str], command: str,
                            rounds: int = PROBE_ROUNDS, seed: int = 0,
                            opponent: str = PROBE_OPPONENT, progress: bool = True) -> str:
    """The Markdown of the report: one row per run group and algorithm (means over seeds,
    Student-t 95 % intervals), then one row per run."""
    started = time.perf_counter()
    probes = probe_groups(
        runs_root, groups, lambda run: probe_run(run, rounds, seed, opponent),
        lambda p: f"goal spread {p.goal_spread:.2f}, agreement {p.greedy_agreement:.2f}",
        keep=lambda run: run.load_config().env_id == GOAL_ENV, what=f"on {GOAL_ENV}",
        progress=progress)
    reached = {run.root: replayed_goals_reached(run)
               for found in probes.values() for run, _, _ in found}
    decisions = ", ".join(str(t) for t in PROBE_DECISIONS)
    lines = [
        "# How much the goal input moves a goal-conditioned agent", "",
        rounds_played(command, rounds, seed, opponent) + " with the real goal; at "
        f"decisions {decisions} of each round still running, its observations so far are "
        f"replayed from the zero state with the desired goal replaced by each of {PROBE_GOALS} "
        "postures achieved in those rounds (what relabelling feeds the network) and by the "
        "real goal. Goal spread: the standard deviation over those goals of the state's value "
        "(the greedy Q; with the minimax head the maximin value of the joint-action game), "
        "averaged over probed states. State spread: the standard deviation over probed states "
        "of the value under the real goal. Agreement: the share of goals under which the "
        "greedy action is the real goal's. A network that ignores its goal has spread 0 and "
        "agreement 1. Goals reached: the share of replayed sequences (20 decisions) whose "
        "goal is reached at one of their decisions, per goal source (from later in the same "
        "episode, from anywhere in the buffer, the real one), averaged over training (the "
        "run's `her/*` tensorboard scalars; – where it logged none). Cells: mean over seeds "
        "with a Student-t 95 % interval (`benchmark/matches/goal_probe.py`).", "",
    ]

    def reached_cells(found: list[ProbedRun]) -> list[str]:
        cells = []
        for source, _ in REPLAY_SOURCES:
            values = [reached[run.root][source] for run, _, _ in found
                      if source in reached[run.root]]
            cells.append(interval_cell(values, 1.0) if values else "–")
        return cells

    sources = [label for _, label in REPLAY_SOURCES]
    header = ["group", "algorithm", "seeds", "goal spread", "state spread", "agreement",
              *sources]
    rows = [[group, algo, len(found),
             interval_cell([p.goal_spread for _, _, p in found]),
             interval_cell([p.state_spread for _, _, p in found]),
             interval_cell([p.greedy_agreement for _, _, p in found], 1.0),
             *reached_cells(found)]
            for (group, algo), found in probes.items()]
    lines += markdown_table(header, rows) + ["", "## Per run", ""]
    header = ["group", "algorithm", "seed", "checkpoint", "states", "goal spread",
              "state spread", "agreement", *sources]
    rows = [[group, algo, run.load_config().seed, timesteps, p.states, f"{p.goal_spread:.2f}",
             f"{p.state_spread:.2f}", f"{p.greedy_agreement:.2f}", *reached_cells([(run, 0, p)])]
            for (group, algo), found in probes.items() for run, timesteps, p in found]
    lines += markdown_table(header, rows)
    lines += ["", f"Total wall time {time.perf_counter() - started:.0f} s.", ""]
    return "\n".join(lines)


__all__ = ["GoalProbe", "build_goal_probe_report", "play_with_real_goal", "probe_goals",
           "probe_run", "replayed_goals_reached", "state_values"]
