"""Expert opponents: state machines over the 7 manoeuvres (docs/reading.md §7), numba, batched.

`make_opponent(name_or_callable, n_rounds, seed)` builds one; `EXPERT_NAMES` lists the
built-in ones: ``expert`` (all-round: neutral / offensive / defensive / floor recovery,
one-step look-ahead of an advantage score), ``pursuit`` (pure / lead pursuit),
``evade`` (break away from the threat's nose, keep energy, avoid the floor),
``straight`` (always steady flight) and ``random`` (uniform from the round's stream).

Layout: ``opponent`` (the objects environments call), ``policies`` (the numba decision
kernels), ``tuning`` (weights and thresholds of the expert logic), ``geometry3d``
(velocity and lift directions). Results are in ``reports/experts.md``.
"""

from envs.experts.opponent import (
    EXPERT_NAMES,
    CallableOpponent,
    ExpertOpponent,
    Opponent,
    make_opponent,
)
from envs.experts.tuning import ExpertTuning

__all__ = [
    "EXPERT_NAMES",
    "CallableOpponent",
    "ExpertOpponent",
    "ExpertTuning",
    "Opponent",
    "make_opponent",
]
