"""Env throughput (``bench perf env``): decisions per second beside the Python reference.

Two settings, each timed for the numba core and for the reference core
(``backend="python"``) playing the same rounds (same seeds, same random red actions drawn
from ``--seed``) in the same run:

(a) one ``TZSG3D-v0`` env built by ``gymnasium.make`` (with its standard wrappers) against
    ``--opponent``;
(b) the native vector env with ``--rounds`` rounds, all stepped by one core call.

JIT compilation is excluded by a warm-up. A per-decision breakdown of setting (a) shows
where the time goes (core step, opponent, the env layer, Gymnasium's wrappers). For the
one-core figure run ``NUMBA_NUM_THREADS=1 taskset -c 0 bench perf env``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import gymnasium as gym
import numba
import numpy as np

from benchmark.experiments.machine import cpu_model
from envs.core import DogfightCore
from envs.dogfight_env import DogfightEnv, resolve_scenario
from envs.experts import make_opponent

if TYPE_CHECKING:
    import gymnasium as gym
    from gymnasium.vector import VectorEnv

WARMUP_DECISIONS = 50
BREAKDOWN_REPEATS = 3
# The throughput goals: setting -> (minimum decisions/s, minimum ratio to the reference).
GOALS: dict[str, tuple[float, float | None]] = {"(a)": (20_000.0, 100.0), "(b)": (100_000.0, None)}
REPORT_PREFACE = (
    "Decisions per second of the public environment APIs, each beside the plain-Python "
    "reference core (`DogfightCore(backend=\"python\")`) playing the same rounds (same seeds, "
    "same random red actions) in the same run. The opponent's decisions are compiled in both "
    "columns (the experts have no Python twin), which makes the ratio conservative. JIT "
    "compilation is excluded by a warm-up. One decision = 1 s of game time = 100 physics "
    "steps of each aircraft."
)


@dataclass(frozen=True)
class Measurement:
    """One timed run: ``decisions`` decisions (all rounds together) in ``seconds``."""

    setting: str
    backend: str
    decisions: int
    seconds: float

    @property
    def rate(self) -> float:
        return self.decisions / self.seconds if self.seconds > 0 else float("nan")


@dataclass(frozen=True)
class Budget:
    """Stop a measurement when either the time or the decision budget is spent."""

    seconds: float
    decisions: int | None

    def spent(self, elapsed: float, decisions: int) -> bool:
        return elapsed >= self.seconds or (self.decisions is not None
                                           and decisions >= self.decisions)


def time_single(env: gym.Env, budget: Budget, seed: int, setting: str, backend: str) -> Measurement:
    """Random red actions from ``seed``; a finished round restarts from the env's own seeds."""
    actions = np.random.default_rng(seed).integers(0, 7, size=1_000_003)
    env.reset(seed=seed)
    for k in range(_warmup_steps(backend, WARMUP_DECISIONS)):
        _, _, terminated, truncated, _ = env.step(int(actions[k]))
        if terminated or truncated:
            env.reset()
    env.reset(seed=seed)
    decisions, start = 0, time.perf_counter()
    step, reset = env.step, env.reset
    while True:
        _, _, terminated, truncated, _ = step(int(actions[decisions % actions.size]))
        decisions += 1
        if terminated or truncated:
            reset()
        if budget.spent(time.perf_counter() - start, decisions):
            break
    return Measurement(setting, backend, decisions, time.perf_counter() - start)


def time_vector(vector: VectorEnv, budget: Budget, seed: int, setting: str,
                backend: str) -> Measurement:
    """All rounds step together; a round's autoreset step (no decision flown) is not counted."""
    n = vector.num_envs
    rng = np.random.default_rng(seed)
    vector.reset(seed=seed)
    for _ in range(_warmup_steps(backend, 3)):
        vector.step(rng.integers(0, 7, size=n))
    vector.reset(seed=seed)
    blocks = np.random.default_rng(seed).integers(0, 7, size=(64, n))
    steps, decisions, restarting = 0, 0, 0
    start = time.perf_counter()
    while True:
        _, _, terminated, truncated, _ = vector.step(blocks[steps % len(blocks)])
        steps += 1
        decisions += n - restarting
        restarting = int(np.count_nonzero(terminated | truncated))
        if budget.spent(time.perf_counter() - start, decisions):
            break
    return Measurement(setting, backend, decisions, time.perf_counter() - start)


def _warmup_steps(backend: str, compiled: int) -> int:
    """Steps that compile the kernels; the interpreted reference needs a single one."""
    return compiled if backend == "numba" else 1


def single_env_breakdown(scenario: str, opponent: str, budget: Budget,
                         seed: int) -> dict[str, float]:
    """Microseconds per decision of each layer of setting (a), numba core."""


    game = resolve_scenario(scenario)
    core = DogfightCore(game, n_rounds=1)
    blue = make_opponent(opponent, 1, seed=seed)
    actions = np.random.default_rng(seed).integers(0, 7, size=(4096, 1))

    def restart() -> None:
        core.reset(seeds=[seed])
        blue.reset(seeds=[seed])

    def core_step(k: int) -> bool:
        result = core.step(actions[k % 4096], actions[(k + 1) % 4096])
        return bool(result.terminated[0] or result.truncated[0])

    def opponent_act(k: int) -> bool:
        blue.act(core, 1)
        return core_step(k)

    def observe(k: int) -> bool:
        core.observation(0)
        return core_step(k)

    raw = DogfightEnv(scenario=game, opponent=opponent)
    wrapped = gym.make("TZSG3D-v0", scenario=game, opponent=opponent)
    layers: dict[str, tuple[Callable[[int], bool], Callable[[], None]]] = {
        "core.step": (core_step, restart),
        "core.step + opponent.act": (opponent_act, restart),
        "core.step + core.observation": (observe, restart),
        "DogfightEnv.step (unwrapped)": _env_stepper(raw, actions, seed),
        "gymnasium.make env.step": _env_stepper(wrapped, actions, seed),
    }
    # Interleaved repeats, best of each: timings on a shared machine only ever get slower.
    share = Budget(max(budget.seconds / (4 * BREAKDOWN_REPEATS), 0.02), budget.decisions)
    best = dict.fromkeys(layers, float("inf"))
    for _ in range(BREAKDOWN_REPEATS):
        for name, (step, restart_layer) in layers.items():
            best[name] = min(best[name], _per_decision(step, restart_layer, share))
    return {name: seconds * 1e6 for name, seconds in best.items()}


def _env_stepper(env: gym.Env, actions: np.ndarray,
                 seed: int) -> tuple[Callable[[int], bool], Callable[[], None]]:
    def step(k: int) -> bool:
        _, _, terminated, truncated, _ = env.step(int(actions[k % 4096, 0]))
        return terminated or truncated

    return step, lambda: env.reset(seed=seed)


def _per_decision(step: Callable[[int], bool], restart: Callable[[], None],
                  budget: Budget) -> float:
    """Mean seconds per call of ``step`` within ``budget`` (restarts not timed)."""
    restart()
    for k in range(WARMUP_DECISIONS):
        if step(k):
            restart()
    restart()
    decisions, timed, k = 0, 0.0, 0
    while not budget.spent(timed, decisions):
        start = time.perf_counter()
        done = step(k)
        timed += time.perf_counter() - start
        decisions += 1
        k += 1
        if done:
            restart()
    return timed / decisions


def machine_description() -> str:
    cpu = cpu_model()
    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()

    return (f"{cpu}; {affinity} core(s) usable of {os.cpu_count()}; "
            f"NUMBA_NUM_THREADS={numba.config.NUMBA_NUM_THREADS}; Python "
            f"{platform.python_version()}, NumPy {np.__version__}, numba {numba.__version__}")


def format_report(results: list[Measurement], breakdown: dict[str, float],
                  args: argparse.Namespace) -> str:
    lines = [
        "| setting | core | decisions | seconds | decisions/s | numba / reference |",
        "|---|---|---:|---:|---:|---:|",
    ]
    by_setting: dict[str, dict[str, Measurement]] = {}
    for m in results:
        by_setting.setdefault(m.setting, {})[m.backend] = m
    for setting, pair in by_setting.items():
        ratio = pair["numba"].rate / pair["python"].rate
        for backend, m in pair.items():
            shown = f"{ratio:,.0f}x" if backend == "numba" else ""
            name = "numba" if backend == "numba" else "python (reference)"
            lines.append(f"| {setting} | {name} | {m.decisions:,} | {m.seconds:.2f} | "
                         f"{m.rate:,.0f} | {shown} |")
    lines += ["", "Per decision, setting (a), numba core, best of "
              f"{BREAKDOWN_REPEATS} interleaved repeats (\"+\" rows add one part to core.step; "
              "the env rows are the whole decision: opponent, core, observation, info):",
              "", "| layer | microseconds / decision |", "|---|---:|"]
    lines += [f"| {name} | {value:.1f} |" for name, value in breakdown.items()]
    lines += ["", "| goal | target | measured | met |", "|---|---|---|---|"]
    for setting, pair in by_setting.items():
        goal = GOALS.get(setting.split()[0])
        if goal is None:
            continue
        rate, ratio = pair["numba"].rate, pair["numba"].rate / pair["python"].rate
        min_rate, min_ratio = goal
        target = f">= {min_rate:,.0f}/s" + (f" and >= {min_ratio:.0f}x" if min_ratio else "")
        met = rate >= min_rate and (min_ratio is None or ratio >= min_ratio)
        lines.append(f"| {setting} | {target} | {rate:,.0f}/s, {ratio:,.0f}x | "
                     f"{'yes' if met else 'no'} |")
    command = (f"bench perf env --scenario {args.scenario} --opponent {args.opponent} "
               f"--rounds {args.rounds} --seconds {args.seconds} --seed {args.seed}")
    if args.decisions is not None:
        command += f" --decisions {args.decisions}"
    lines += ["", f"Command: `{command}`", f"Machine: {machine_description()}"]
    return "\n".join(lines)
