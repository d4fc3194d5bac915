"""Opponent objects: what the environments call to get the non-learning side's actions.

`make_opponent(name_or_callable, n_rounds, seed)` returns an object with
`act(core, side) -> int64[N]` and `reset(mask=None, seeds=None)`. Built-in experts read
only `core.state[:, side]` (their own aircraft) and `core.sensed(side)` (their latest
sensor frame of the opponent); a user callable receives that side's 14-dim observation.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np

from envs import rng
from envs.experts import policies
from envs.experts.levels import EXPERT_LEVELS, STRONGEST, degrade_batch
from envs.experts.tuning import NEUTRAL, ExpertTuning
from envs.layout import N_ACTIONS

MIXTURE = "mixture"
MIXTURE_MEMBERS: tuple[str, ...] = (
    "straight", "random", "pursuit", "evade", *EXPERT_LEVELS, "expert",
)
"""``mixture``: each round's opponent drawn from these, by the round's seed (uniformly
unless `member_weights` says otherwise)."""
EXPERT_NAMES: tuple[str, ...] = (
    "expert", "pursuit", "evade", "straight", "random", *EXPERT_LEVELS, MIXTURE,
)
_KINDS: dict[str, int] = {
    **dict.fromkeys(EXPERT_LEVELS, policies.EXPERT_KIND),
    "expert": policies.EXPERT_KIND,
    "pursuit": policies.PURSUIT_KIND,
    "evade": policies.EVADE_KIND,
    "straight": policies.STRAIGHT,
    "random": policies.RANDOM,
}


@runtime_checkable
class Opponent(Protocol):
    """What an environment needs from the side it does not train."""

    n_rounds: int

    def act(self, core: Any, side: int) -> np.ndarray: ...

    def reset(
        self, mask: np.ndarray | None = None, seeds: int | Sequence[int] | None = None
    ) -> None: ...


def _select(n_rounds: int, mask: np.ndarray | None) -> np.ndarray:
    if mask is None:
        return np.arange(n_rounds)
    mask = np.asarray(mask, dtype=bool)
    if mask.shape != (n_rounds,):
        raise ValueError(f"reset mask has shape {mask.shape}; expected ({n_rounds},)")
    return np.flatnonzero(mask)


def _seeds_for(
    idx: np.ndarray, n_rounds: int, seeds: int | Sequence[int] | None
) -> np.ndarray | None:
    """Seeds for the selected rounds, read as `DogfightCore.reset` reads them.

    An int `s` seeds the selected rounds `s, s + 1, ...`; a sequence covers either all N
    rounds or only the selected ones.
    """
    if seeds is None:
        return None
    if np.isscalar(seeds):
        return int(seeds) + np.arange(idx.size)  # type: ignore[arg-type]
    seeds = np.asarray(seeds, dtype=np.int64).reshape(-1)
    if seeds.size == n_rounds:
        return seeds[idx]
    if seeds.size == idx.size:
        return seeds
    raise ValueError(
        f"reset got {seeds.size} seeds; expected {n_rounds} (one per round) "
        f"or {idx.size} (one per reset round)"
    )


def _limits_from(core: Any) -> np.ndarray:
    """The aircraft limits vector (`AircraftLimits.as_array` layout) the core flies with."""
    limits = core.limits
    if hasattr(limits, "as_array"):
        limits = limits.as_array()
    return np.asarray(limits, dtype=np.float64)


def stream_states(seeds: np.ndarray, stream: int) -> np.ndarray:
    """One RNG state per round seed, on a stream apart from the core's and the other side's.

    The core seeds round i's sensor stream with `SeedSequence(seed_i)`; an opponent's
    stream is `SeedSequence(seed_i, spawn_key=(_SALT, stream))`, so the same round seed
    gives unrelated draws for the core, red's opponent object and blue's.
    """
    return rng.seed_states(seeds, spawn_key=(_SALT, int(stream)))


_SALT = 0x6F70706F  # "oppo": keeps opponent streams apart from the core's


class ExpertOpponent:
    """A built-in expert over N rounds: per-round behaviour mode and RNG stream."""

    def __init__(
        self,
        name: str,
        n_rounds: int = 1,
        seed: int = 0,
        tuning: ExpertTuning | None = None,
        stream: int = 0,
    ) -> None:
        if name not in _KINDS:
            raise ValueError(f"unknown expert {name!r}; allowed: {', '.join(EXPERT_NAMES)}")
        if n_rounds < 1:
            raise ValueError(f"n_rounds must be >= 1, got {n_rounds}")
        self.name = name
        self.n_rounds = int(n_rounds)
        self.kind = _KINDS[name]
        self.level = EXPERT_LEVELS.get(name, STRONGEST)
        self._held = np.zeros(self.n_rounds, dtype=np.int64)
        self._age = np.zeros(self.n_rounds, dtype=np.int64)
        self.tuning = tuning or ExpertTuning()
        self._table = self.tuning.weight_table()
        self._params = self.tuning.params()
        self.modes = np.full(self.n_rounds, NEUTRAL, dtype=np.int64)
        self.stream = int(stream)
        self.rng_state = stream_states(int(seed) + np.arange(self.n_rounds), self.stream)
        self._out = np.zeros(self.n_rounds, dtype=np.int64)
        self._limits: np.ndarray | None = None
        self._limits_owner: Any = None

    def reset(
        self, mask: np.ndarray | None = None, seeds: int | Sequence[int] | None = None
    ) -> None:
        """Back to the neutral mode; reseed the selected rounds' streams when seeds are given.

        Without seeds a round's stream carries on, which keeps auto-reset runs reproducible.
        """
        idx = _select(self.n_rounds, mask)
        self.modes[idx] = NEUTRAL
        self._age[idx] = 0
        chosen = _seeds_for(idx, self.n_rounds, seeds)
        if chosen is not None:
            self.rng_state[idx] = stream_states(chosen, self.stream)

    def act(self, core: Any, side: int) -> np.ndarray:
        """Actions for every round (done rounds included; the core ignores them)."""
        # views, not copies (the kernel reads strided rows)
        own = np.asarray(core.state[:, side], dtype=np.float64)
        opp = np.asarray(core.sensed(side), dtype=np.float64)
        if own.shape[0] != self.n_rounds:
            raise ValueError(
                f"opponent {self.name!r} was built for {self.n_rounds} rounds, "
                f"the core has {own.shape[0]}"
            )
        if self._limits_owner is not core:
            self._limits, self._limits_owner = _limits_from(core), core
        policies.decide_batch(
            self.kind, own, opp, self.modes, self.rng_state, self._table, self._params,
            self._limits, self._out,
        )
        if self.level is not STRONGEST:
            degrade_batch(self._out, self._held, self._age, self.rng_state,
                          self.level.noise, self.level.decision_every)
        return self._out.copy()


def member_weights(weights: Mapping[str, float] | None) -> np.ndarray:
    """The draw weight of each of `MIXTURE_MEMBERS`, in their order: a member `weights`
    does not name weighs 1, so ``{"straight": 3}`` draws `straight` in 3 rounds of 10."""
    out = np.ones(len(MIXTURE_MEMBERS))
    for name, weight in (weights or {}).items():
        if name not in MIXTURE_MEMBERS:
            raise ValueError(f"mixture_weights: unknown member {name!r}; allowed: "
                             f"{', '.join(MIXTURE_MEMBERS)}")
        if isinstance(weight, bool) or not isinstance(weight, int | float) \
                or not math.isfinite(weight) or weight < 0:
            raise ValueError(f"mixture_weights.{name}: expected a finite number >= 0, "
                             f"got {weight!r}")
        out[MIXTURE_MEMBERS.index(name)] = float(weight)
    if out.sum() <= 0:
        raise ValueError("mixture_weights: at least one member needs a weight above 0")
    return out


class MixtureOpponent:
    """Every round plays one of ``MIXTURE_MEMBERS``, drawn at its reset from the round's
    seed (a training opponent that shows every kind of flight, weakest to strongest);
    `weights` as `member_weights` (None: uniform)."""

    def __init__(self, n_rounds: int = 1, seed: int = 0, tuning: ExpertTuning | None = None,
                 stream: int = 0, weights: Mapping[str, float] | None = None) -> None:
        self.name = MIXTURE
        self.n_rounds = int(n_rounds)
        self.members = [ExpertOpponent(name, n_rounds, seed, tuning, stream)
                        for name in MIXTURE_MEMBERS]
        self.stream = int(stream)
        share = member_weights(weights)
        # Equal weights keep the uniform draw's own arithmetic, so its rounds stay the same.
        self.bounds = None if np.all(share == share[0]) else np.cumsum(share) / share.sum()
        self.choice = np.zeros(self.n_rounds, dtype=np.int64)
        self._draw(np.arange(self.n_rounds), int(seed) + np.arange(self.n_rounds))

    def _draw(self, idx: np.ndarray, seeds: np.ndarray) -> None:
        states = stream_states(seeds, self.stream + _MIXTURE_STREAM)
        last = len(self.members) - 1
        for k, i in enumerate(idx):
            u = rng.next_uniform(states, k)
            if self.bounds is None:
                self.choice[i] = min(int(u * len(self.members)), last)
            else:
                self.choice[i] = min(int(np.searchsorted(self.bounds, u, side="right")), last)

    def reset(
        self, mask: np.ndarray | None = None, seeds: int | Sequence[int] | None = None
    ) -> None:
        """Reset every member; with seeds, draw the chosen rounds' opponents again."""
        for member in self.members:
            member.reset(mask, seeds)
        idx = _select(self.n_rounds, mask)
        chosen = _seeds_for(idx, self.n_rounds, seeds)
        if chosen is not None:
            self._draw(idx, chosen)

    def act(self, core: Any, side: int) -> np.ndarray:
        out = np.empty(self.n_rounds, dtype=np.int64)
        for k, member in enumerate(self.members):
            rounds = self.choice == k
            if rounds.any():
                out[rounds] = member.act(core, side)[rounds]
        return out


_MIXTURE_STREAM = 1 << 20  # the draw of members, apart from any member's own stream


class CallableOpponent:
    """Wraps `fn(observation_14) -> int`, called once per round per decision."""

    def __init__(self, fn: Callable[[np.ndarray], int], n_rounds: int = 1) -> None:
        self.fn = fn
        self.n_rounds = int(n_rounds)

    def reset(
        self, mask: np.ndarray | None = None, seeds: int | Sequence[int] | None = None
    ) -> None:
        """Stateless: nothing to reset."""

    def act(self, core: Any, side: int) -> np.ndarray:
        obs = core.observation(side)
        out = np.empty(obs.shape[0], dtype=np.int64)
        for i in range(obs.shape[0]):
            a = int(self.fn(obs[i]))
            if not 0 <= a < N_ACTIONS:
                raise ValueError(
                    f"opponent callable {getattr(self.fn, '__name__', self.fn)!r} returned "
                    f"action {a}; allowed: 0..{N_ACTIONS - 1}"
                )
            out[i] = a
        return out


def make_opponent(
    name_or_callable: str | Callable[[np.ndarray], int] | Opponent,
    n_rounds: int = 1,
    seed: int = 0,
    tuning: ExpertTuning | None = None,
    stream: int = 0,
    mixture_weights: Mapping[str, float] | None = None,
) -> Opponent:
    """An expert by name (see `EXPERT_NAMES`), a wrapped callable, or an opponent as is.

    `stream` separates the random streams of two opponents built from the same seed (the
    two sides of `bench play`); `tuning` replaces the experts' default weights;
    `mixture_weights` the ``mixture``'s draw weights (see `MixtureOpponent`).
    """
    if name_or_callable == MIXTURE:
        return MixtureOpponent(n_rounds, seed, tuning, stream, mixture_weights)
    if isinstance(name_or_callable, str):
        return ExpertOpponent(name_or_callable, n_rounds, seed, tuning, stream)
    if isinstance(name_or_callable, Opponent):
        return name_or_callable
    if callable(name_or_callable):
        return CallableOpponent(name_or_callable, n_rounds)
    raise TypeError(
        f"opponent must be one of {', '.join(EXPERT_NAMES)}, a callable or an Opponent; "
        f"got {type(name_or_callable).__name__}"
    )
