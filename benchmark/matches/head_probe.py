"""How an agent with the minimax head values and acts against the opponent it actually meets.

The head of the paper's Algorithm 2 learns ``Q(s, u, v)`` over joint actions and values a
state at ``V(s) = max_x min_v sum_u x_u Q(s, u, v)``: the value against the opponent's best
reply to the agent's maximin strategy ``x``, in every state and every later one (its target
bootstraps on ``V(s')``). Against a fixed opponent that value is a lower bound, and the
strategy that attains it need not be the one that beats this opponent. The probe plays
greedy rounds (the strategy's most probable action, as evaluation acts) and at every
decision reads from the joint-action game of the agent's network, with ``v*`` the action the
opponent actually flew that decision:

- how mixed ``x`` is: the probability of its most probable action, and the share of
  decisions where that is below 0.99;
- whether ``v*`` is a best reply to ``x`` (its column value ``x^T Q[:, v*]`` within 1e-6 of
  the payoff range of ``V``), and the margin ``x^T Q[:, v*] - V`` (the worst case the value
  assumes beyond what the opponent did);
- the best response to ``v*``: ``max_u Q(s, u, v*) - V``, and the share of decisions where
  the action flown is one (what an agent that knew the reply would gain and do);
- the return the round went on to pay, ``G_t = sum_k gamma^k r_{t+k}`` (bootstrapped at a
  time limit by the network's own ``V`` of the last observation, as the training target is),
  minus ``V``, and their correlation over decisions: how far the value sits from what this
  opponent lets the agent earn, and whether it ranks the states as the returns do.

A run without the head is probed as a one-column game (``V = max_u Q(s, u)``): its value
columns are the baseline the head's are read against, its head columns are left empty.

A head with an opponent model (``opponent_model``, not the paper's method) acts and
bootstraps on the best response to its model ``p(v | o<=t)`` instead of the maximin: for it
``x`` is that (pure) best response and ``V = max_u sum_v p(v) Q(s, u, v)``, so the same
columns say how far the model's expectation sits from the reply flown and from the return;
one more column, ``p(v*)``, the probability the model gave the reply flown, says how well it
predicts this opponent (empty for the other heads). A head with ``uniform_reply`` is read
the same way with ``p`` uniform. An opponent model without the head is an auxiliary loss
only: such a run is probed as a run without the head.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

from algos.minimax import solve_matrix_games
from algos.minimax_dqn import MinimaxDQNPolicy
from algos.policies.recurrent_q import RecurrentQPolicy
from benchmark.experiments.runs import RunPaths, make_vector_env
from benchmark.matches.probe_runs import (
    ProbedRun,
    interval_cell,
    last_checkpoint,
    probe_groups,
    rounds_played,
)
from benchmark.reporting.report_file import markdown_table

PROBE_ROUNDS = 10
PROBE_OPPONENT = "expert"
MIXED_BELOW = 0.99  # a strategy whose most probable action has less is counted as mixed
REPLY_TOLERANCE = 1e-6  # of the game's payoff range: a column this close to V is a best reply


@dataclass(frozen=True)
class PlayedRound:
    """One greedy round: observations ``[T + 1]`` (the last one after the final decision),
    own and opponent actions and rewards ``[T]``, and whether it ended by the game's rules
    (``False``: cut off by the time limit)."""

    observations: Any
    actions: np.ndarray
    opponent_actions: np.ndarray
    rewards: np.ndarray
    terminated: bool


@dataclass(frozen=True)
class HeadProbe:
    """Per-decision means over the probed rounds (see the module docstring)."""

    decisions: int
    top_probability: float
    mixed_share: float
    actual_is_best_reply: float
    actual_margin: float
    best_response_gain: float
    acts_best_response: float
    return_gap: float
    return_correlation: float
    value_spread: float
    reply_probability: float
    maximin: bool = True
    """Whether V is the maximin (the worst case over replies), not a best response's value."""


def has_minimax_head(policy: Any) -> bool:
    """Whether ``policy`` outputs joint-action values (feed-forward or recurrent)."""
    if isinstance(policy, RecurrentQPolicy):
        return policy.minimax
    return isinstance(policy, MinimaxDQNPolicy)


def _row(observation: Any, i: int) -> Any:
    if isinstance(observation, dict):
        return {key: np.array(value[i]) for key, value in observation.items()}
    return np.array(observation[i])


def _stack(rows: list[Any]) -> Any:
    if isinstance(rows[0], dict):
        return {key: np.stack([row[key] for row in rows]) for key in rows[0]}
    return np.stack(rows)


def play_rounds(model: Any, env: Any, rounds: int, seed: int) -> list[PlayedRound]:
    """``rounds`` greedy rounds of ``env`` (a vector env that plays each round once),
    seeded from ``seed``, with the opponent's action of each decision."""
    observation, _ = env.reset(seed=int(seed))
    seen: list[list[Any]] = [[] for _ in range(rounds)]
    flown: list[list[tuple[int, int, float]]] = [[] for _ in range(rounds)]
    ended = np.zeros(rounds, dtype=bool)
    active = np.ones(rounds, dtype=bool)
    state: Any = None
    episode_start = np.ones(rounds, dtype=bool)
    while active.any():
        for i in np.flatnonzero(active):
            seen[i].append(_row(observation, i))
        actions, state = model.predict(observation, state=state, episode_start=episode_start,
                                       deterministic=True)
        episode_start = np.zeros(rounds, dtype=bool)
        observation, reward, terminated, truncated, info = env.step(actions)
        done = np.asarray(terminated) | np.asarray(truncated)
        for i in np.flatnonzero(active):
            flown[i].append((int(actions[i]), int(info["opponent_action"][i]), float(reward[i])))
            if done[i]:
                seen[i].append(_row(observation, i))
                ended[i] = bool(terminated[i])
        active &= ~done
    return [PlayedRound(_stack(seen[i]), np.array([a for a, _, _ in flown[i]]),
                        np.array([v for _, v, _ in flown[i]]),
                        np.array([r for _, _, r in flown[i]], dtype=np.float64), bool(ended[i]))
            for i in range(rounds)]


def _recurrent_outputs(policy: RecurrentQPolicy, observations: Any) -> th.Tensor:
    """The network's outputs ``[T, n_outputs]`` over a round, unrolled from the zero state
    as it acted from the round's start."""
    if isinstance(observations, dict):
        batch: Any = {k: th.as_tensor(v[None], device=policy.device)
                      for k, v in observations.items()}
    else:
        batch = th.as_tensor(observations[None], device=policy.device)
    with th.no_grad():
        q, _ = policy.q_net(policy.features(batch, 2))
    return q[0]


def round_games(policy: Any, observations: Any) -> th.Tensor:
    """The joint-action games ``[T, |U|, |V|]`` of a round's observations ``[T, ...]``
    (``[T, |U|, 1]`` without the head); a recurrent network unrolls them from the zero
    state, as it acted from the round's start."""
    if isinstance(policy, RecurrentQPolicy):
        q = _recurrent_outputs(policy, observations)
        return (policy.joint_q(q) if policy.minimax else policy.own_q(q)[:, :, None]).cpu()
    obs, _ = policy.obs_to_tensor(observations)
    with th.no_grad():
        if isinstance(policy, MinimaxDQNPolicy):
            return policy.q_matrix(obs).cpu()
        return policy.q_net(obs)[:, :, None].cpu()


def opponent_model_probabilities(policy: RecurrentQPolicy, observations: Any) -> th.Tensor:
    """The opponent model's ``p(v | o<=t)`` ``[T, |V|]`` over a round's observations."""
    q = _recurrent_outputs(policy, observations)
    return th.softmax(policy.opponent_logits(q), dim=-1).cpu()


def best_response_games(games: th.Tensor, probabilities: th.Tensor
                        ) -> tuple[th.Tensor, th.Tensor]:
    """``V = max_u sum_v p(v) Q(s, u, v)`` ``[T]`` and the (pure) best response ``x``
    ``[T, |U|]`` to the opponent model, as an opponent-model head acts and bootstraps."""
    expected = th.einsum("tuv,tv->tu", games, probabilities)
    values, best = expected.max(dim=1)
    return values, th.nn.functional.one_hot(best, games.shape[1]).to(games.dtype)


def discounted_returns(rewards: np.ndarray, gamma: float, bootstrap: float) -> np.ndarray:
    """``G_t = r_t + gamma G_{t+1}`` with ``G_T = bootstrap``, for every decision ``t``."""
    returns = np.empty(len(rewards), dtype=np.float64)
    carried = float(bootstrap)
    for t in range(len(rewards) - 1, -1, -1):
        carried = float(rewards[t]) + gamma * carried
        returns[t] = carried
    return returns


def probe_head(model: Any, make_env: Callable[[int], Any], rounds: int = PROBE_ROUNDS,
               seed: int = 0) -> HeadProbe:
    """Probe ``model`` over ``rounds`` rounds of ``make_env(rounds)``, seeded from ``seed``
    (see the module docstring; without the head, only the value columns are filled)."""
    policy = model.policy
    head = has_minimax_head(policy)
    if rounds < 1:
        raise ValueError(f"rounds must be >= 1, got {rounds}")
    best_response = head and bool(getattr(policy, "best_responds", False))
    modelled = best_response and policy.opponent_model
    env = make_env(rounds)
    try:
        played = play_rounds(model, env, rounds, seed)
    finally:
        env.close()
    columns: dict[str, list[np.ndarray]] = {}
    for game_round in played:
        games = round_games(policy, game_round.observations).double()
        if best_response:
            n_steps, _, n_replies = games.shape
            probabilities = (opponent_model_probabilities(policy, game_round.observations)
                             if modelled else th.full((n_steps, n_replies), 1.0 / n_replies))
            values, strategies = best_response_games(games, probabilities.double())
        else:
            values, strategies = solve_matrix_games(games)
        bootstrap = 0.0 if game_round.terminated else float(values[-1])
        q, x, v = games[:-1], strategies[:-1], values[:-1]
        steps = th.arange(len(q))
        reply = th.as_tensor(game_round.opponent_actions if head
                             else np.zeros_like(game_round.opponent_actions))
        if modelled:
            columns.setdefault("p_reply", []).append(
                probabilities[:-1][steps, reply].double().numpy())
        against_reply = q[steps, :, reply]  # [T, |U|]: Q(s, u, v*)
        margin = th.einsum("tu,tu->t", x, against_reply) - v
        flat = q.flatten(start_dim=1)
        tolerance = REPLY_TOLERANCE * (flat.amax(dim=1) - flat.amin(dim=1))
        best = against_reply.amax(dim=1)
        acted = against_reply[steps, th.as_tensor(game_round.actions)]
        returns = discounted_returns(game_round.rewards, float(model.gamma), bootstrap)
        for key, column in (
            ("top", x.amax(dim=1)), ("margin", margin), ("reply", margin <= tolerance),
            ("gain", best - v), ("acts_best", acted >= best - tolerance),
            ("return", th.as_tensor(returns)), ("value", v),
        ):
            columns.setdefault(key, []).append(column.double().numpy())
    joined = {key: np.concatenate(parts) for key, parts in columns.items()}
    value, returns = joined["value"], joined["return"]

    def head_only(x: float) -> float:
        return float(x) if head else math.nan

    return HeadProbe(
        decisions=len(value),
        top_probability=head_only(joined["top"].mean()),
        mixed_share=head_only((joined["top"] < MIXED_BELOW).mean()),
        actual_is_best_reply=head_only(joined["reply"].mean()),
        actual_margin=head_only(joined["margin"].mean()),
        best_response_gain=head_only(joined["gain"].mean()),
        acts_best_response=head_only(joined["acts_best"].mean()),
        return_gap=float((returns - value).mean()),
        return_correlation=float(np.corrcoef(value, returns)[0, 1])
        if value.std() > 0 and returns.std() > 0 else math.nan,
        value_spread=float(value.std()),
        reply_probability=float(joined["p_reply"].mean()) if modelled else math.nan,
        maximin=not best_response,
    )


def probe_run(run: RunPaths, rounds: int = PROBE_ROUNDS, seed: int = 0,
              opponent: str = PROBE_OPPONENT) -> tuple[int, HeadProbe]:
    """The run's last checkpoint on disk and its probe, in the game it learned, from the
    scenario's own posture against ``opponent``."""
    config = run.load_config()
    timesteps, model = last_checkpoint(run)

    def make_env(n: int) -> Any:
        return make_vector_env(config, n, opponent, fixed_posture=True, autoreset=False)

    return timesteps, probe_head(model, make_env, rounds=rounds, seed=seed)


_COLUMNS: tuple[tuple[str, str, float, float], ...] = (
    # (field, header, low bound, high bound) of each probe cell
    ("top_probability", "top probability", 0.0, 1.0),
    ("mixed_share", "mixed", 0.0, 1.0),
    ("actual_is_best_reply", "actual is a best reply", 0.0, 1.0),
    ("actual_margin", "actual − V", 0.0, np.inf),
    ("best_response_gain", "best response − V", 0.0, np.inf),
    ("acts_best_response", "flies a best response", 0.0, 1.0),
    ("return_gap", "return − V", -np.inf, np.inf),
    ("return_correlation", "corr(V, return)", -1.0, 1.0),
    ("value_spread", "spread of V", 0.0, np.inf),
    ("reply_probability", "p(v*)", 0.0, 1.0),
)


# columns bounded below by 0 only where V is the maximin (the worst case over replies)
_MAXIMIN_BOUNDED = frozenset({"actual_margin", "best_response_gain"})


def _number(x: float) -> str:
    return "–" if math.isnan(x) else f"{x:.2f}"


def build_head_probe_report(runs_root: Path | str, groups: list[str], command: str,
                            rounds: int = PROBE_ROUNDS, seed: int = 0,
                            opponent: str = PROBE_OPPONENT, progress: bool = True) -> str:
    """The Markdown of the report: one row per run group and algorithm (means over seeds,
    Student-t 95 % intervals), then one row per run."""
    started = time.perf_counter()
    found = probe_groups(
        runs_root, groups, lambda run: probe_run(run, rounds, seed, opponent),
        lambda p: f"return − V {p.return_gap:.2f}, corr {p.return_correlation:.2f}",
        progress=progress)
    lines = [
        "# How the minimax head values the opponent it meets", "",
        rounds_played(command, rounds, seed, opponent) + ", flying its maximin "
        "strategy's most probable action. At every decision, with V the maximin value of its "
        "network's joint-action game and v* the action the opponent flew: top probability, "
        f"the maximin strategy's largest probability (mixed: the share below {MIXED_BELOW}); "
        "actual is a best reply, the share of decisions where v*'s column, valued at the "
        "strategy, is the minimum V assumes; actual − V, that column's value above V; best "
        "response − V, the best own action's value against v* above V; flies a best "
        "response, the share where the action flown is one; return − V, the discounted "
        "return the round went on to pay (bootstrapped by V at the time limit) above V; "
        "corr(V, return), their correlation over decisions; spread of V, its standard "
        "deviation over decisions (the scale). A run without the head is read as a "
        "one-column game, V = max_u Q(s, u): its value columns are the baseline, its head "
        "columns empty (–). A head with an opponent model (not the paper's method) is read "
        "at the strategy it flies, the best response to its model, with V that response's "
        "expected value; p(v*), the probability its model gave v* (empty for the other "
        "heads); a head with a uniform reply (`uniform_reply`) likewise, with the model "
        "uniform. Per-decision means "
        "per run; cells: mean over seeds with a Student-t 95 % interval "
        "(`benchmark/matches/head_probe.py`).", "",
    ]

    def cells(probes: list[HeadProbe]) -> list[str]:
        # against a best response's expectation the reply flown can be worth less than V
        expected = not all(p.maximin for p in probes)
        return [interval_cell([getattr(p, field) for p in probes], high,
                              -np.inf if expected and field in _MAXIMIN_BOUNDED else low)
                for field, _, low, high in _COLUMNS]

    headers = [header for _, header, _, _ in _COLUMNS]
    rows = [[group, algo, len(runs), *cells([p for _, _, p in runs])]
            for (group, algo), runs in found.items()]
    lines += markdown_table(["group", "algorithm", "seeds", *headers], rows)
    lines += ["", "## Per run", ""]
    per_run: list[ProbedRun] = [probed for runs in found.values() for probed in runs]
    rows = [[run.root.parts[-4], run.root.parts[-3], run.load_config().seed, timesteps,
             p.decisions, *(_number(getattr(p, field)) for field, _, _, _ in _COLUMNS)]
            for run, timesteps, p in per_run]
    lines += markdown_table(["group", "algorithm", "seed", "checkpoint", "decisions", *headers],
                            rows)
    lines += ["", f"Total wall time {time.perf_counter() - started:.0f} s.", ""]
    return "\n".join(lines)


__all__ = ["HeadProbe", "PlayedRound", "best_response_games", "build_head_probe_report",
           "discounted_returns", "has_minimax_head", "opponent_model_probabilities",
           "play_rounds", "probe_head", "probe_run", "round_games"]
