"""Difficulty levels of the all-round expert: the same state machine, reacting more slowly
and erring more often (a curriculum of opponents, and Fig. 11 against each level).

A level is data: ``noise`` is the probability that a decision is replaced by a uniformly
random manoeuvre (drawn from the round's own stream, so a seed fixes it), and
``decision_every`` the number of decisions the expert holds a choice before acting on the
state machine again (a reaction time of that many seconds). ``expert`` itself is the
strongest level (no noise, a new choice every decision).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numba
import numpy as np

from envs import layout, rng
from envs.kernel_cache import refresh_stale_caches
from envs.layout import N_ACTIONS
from envs.rng import next_uniform


@dataclass(frozen=True)
class ExpertLevel:
    """How much weaker than ``expert`` a level plays."""

    noise: float
    decision_every: int
    description: str


# Weakest first; the numbers are ours (the paper names no levels), chosen to span the
# range between a random pilot and the expert.
EXPERT_LEVELS: dict[str, ExpertLevel] = {
    "expert_1": ExpertLevel(0.5, 3, "half its choices random, re-decides every 3 s"),
    "expert_2": ExpertLevel(0.25, 2, "a quarter of its choices random, re-decides every 2 s"),
    "expert_3": ExpertLevel(0.1, 1, "one choice in ten random, re-decides every second"),
}
STRONGEST = ExpertLevel(0.0, 1, "the all-round expert itself")


@numba.njit(cache=True)
def degrade_batch(out: np.ndarray, held: np.ndarray, age: np.ndarray, rng_state: np.ndarray,
                  noise: float, decision_every: int) -> None:
    """Turn the expert's choices ``out`` into the level's: held between re-decisions
    (``held``/``age`` per round), then replaced by a random manoeuvre with prob. ``noise``."""
    for i in range(out.shape[0]):
        if age[i] % decision_every == 0:
            held[i] = out[i]
            if noise > 0.0 and next_uniform(rng_state, i) < noise:
                held[i] = min(int(next_uniform(rng_state, i) * N_ACTIONS), N_ACTIONS - 1)
        out[i] = held[i]
        age[i] += 1


refresh_stale_caches("expert_levels", (sys.modules[__name__],),
                     (sys.modules[__name__], rng, layout))
