"""Micro-benchmark of the kernels below ``bench perf env``, without any Python in the loop.

Run ``NUMBA_NUM_THREADS=1 taskset -c 0 .venv/bin/python -m benchmark.perf.kernels``.

- physics: nanoseconds per aircraft step of each path of the manoeuvre law and dynamics,
  one aircraft flying all 7 manoeuvres, 100 steps each, inside one compiled loop;
- game: microseconds per round and decision of the core's ``decision_step`` and of the
  expert's ``decide_batch`` over ``--rounds`` rounds (expert against expert, fig9c).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

from envs import core_kernels as ck
from envs.aircraft import LIM_V_MAX, LIM_V_MIN, load_aircraft
from envs.core import DogfightCore
from envs.dynamics import DT, FRAME_SIZE, GAMMA, MU, PSI, G, angles_from_frame, euler_step_limited
from envs.dynamics import frame_from_angles as build_frame
from envs.experts import make_opponent, policies
from envs.maneuvers import (
    frame_law_step,
    maneuver_controls,
    maneuver_setpoints,
)


@njit(cache=True)
def _unfused(state: np.ndarray, limits: np.ndarray, decisions: int) -> float:
    for k in range(decisions):
        action = k % 7
        for _ in range(100):
            nx, nz, p = maneuver_controls(action, state, limits, G)
            euler_step_limited(state, nx, nz, p, DT, G, limits[LIM_V_MIN], limits[LIM_V_MAX])
    return state[0]


@njit(cache=True)
def _carried(state: np.ndarray, limits: np.ndarray, decisions: int) -> float:
    frame = np.empty(FRAME_SIZE)
    for k in range(decisions):
        action = k % 7
        build_frame(state[GAMMA], state[PSI], state[MU], frame)
        nx_set, nz_set, p_set = maneuver_setpoints(action, limits)
        for _ in range(100):
            frame_law_step(state, frame, nx_set, nz_set, p_set, limits, DT, G)
        angles_from_frame(frame, state)
    return state[0]


PATHS = {
    "maneuver_controls + euler_step_limited": _unfused,
    "frame_law_step (carried frame)": _carried,
}


def game_kernels(rounds: int, decisions: int, repeats: int) -> dict[str, float]:
    """Best-of-``repeats`` microseconds per round-decision of the core and of the expert."""

    core = DogfightCore("fig9c", n_rounds=rounds)
    red = make_opponent("expert", rounds, seed=1)
    blue = make_opponent("expert", rounds, seed=0)
    out_f = np.empty((ck.F_SIZE, rounds))
    out_i = np.empty((ck.I_SIZE, rounds), dtype=np.int64)
    out_b = np.empty((ck.B_SIZE, rounds), dtype=np.bool_)
    best = {"core decision_step": float("inf"), "expert decide_batch": float("inf")}
    for repeat in range(repeats + 1):  # the first pass compiles
        core.reset(seeds=1000 * repeat)
        red.reset(seeds=0)
        blue.reset(seeds=0)
        spent = {name: 0.0 for name in best}
        count = 0
        for _ in range(decisions):
            own = core.state[:, 1]
            t0 = time.perf_counter()
            policies.decide_batch(
                blue.kind, own, core.sensed(1), blue.modes, blue.rng_state, blue._table,
                blue._params, core.limits.as_array(), blue._out,
            )  # fmt: skip
            t1 = time.perf_counter()
            red_action = red.act(core, 0)
            t2 = time.perf_counter()
            ck.decision_step(
                core._params, red_action, blue._out, core._state, core._sensed, core._clock,
                core._counters, core._done, core._rng, core._history, out_f, out_i, out_b,
            )  # fmt: skip
            t3 = time.perf_counter()
            spent["expert decide_batch"] += t1 - t0
            spent["core decision_step"] += t3 - t2
            count += rounds
            if core.done.any():
                done = core.done.copy()
                core.reset(mask=done)
                red.reset(done)
                blue.reset(done)
        if repeat:
            for name in best:
                best[name] = min(best[name], spent[name] / count * 1e6)
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--decisions", type=int, default=20_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=256)
    args = parser.parse_args(argv)
    limits = load_aircraft("default").as_array()
    start = np.array([0.0, 0.0, 8000.0, 300.0, 0.1, 0.2, 0.3])
    for name, kernel in PATHS.items():
        kernel(start.copy(), limits, 2)
        best = float("inf")
        for _ in range(args.repeats):
            state = start.copy()
            t0 = time.perf_counter()
            kernel(state, limits, args.decisions)
            best = min(best, time.perf_counter() - t0)
        print(f"{name:42s} {best / (100 * args.decisions) * 1e9:7.1f} ns / aircraft step")
    for name, value in game_kernels(args.rounds, 40, args.repeats).items():
        print(f"{name:42s} {value:7.2f} us / round-decision ({args.rounds} rounds)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
