"""``DogfightCore``: N rounds of the two-player game stepped as arrays, the one source of truth.

Every public API (gymnasium env, vector env, PettingZoo env, the benchmark runner) wraps
this class. It holds the true states of both aircraft in every round, each side's latest
sensor frame of its opponent, health, weapon timers and the round clock, and advances all of
them by one decision per :meth:`DogfightCore.step` (one call into a compiled kernel looping
over the ``physics_steps_per_decision`` physics steps; see :mod:`envs.core_kernels` for the
order of events inside a physics step). It knows nothing of learning: red's reward is
reported with every term separately and the APIs decide what to do with it.

Randomness (sensor frame timing and noise, optional initial-state perturbation) comes from
one counter-based stream per round (:mod:`envs.rng`), so round ``i`` of a batched core
equals a single-round core reset with the same seed, and the ``"python"`` backend (the same
kernels interpreted, on the reference dynamics) equals the ``"numba"`` one.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from envs import core_kernels as ck
from envs import layout
from envs.aircraft import AircraftLimits, load_aircraft
from envs.layout import BLUE, N_ACTIONS, OBS_SIZE, RED, REWARD_TERMS, STATE_SIZE
from envs.observation import observation_scales
from envs.outcomes import END_REASONS, OUTCOME_NAMES
from envs.rng import seed_states
from envs.scenario import Scenario, aircraft_source, load_scenario
from envs.sensors import latency_steps

BACKENDS: tuple[str, ...] = ("numba", "python")
_ACTION_RANGE = f"0..{N_ACTIONS - 1}"


@dataclass(slots=True)
class StepResult:
    """What one decision did, per round (arrays of length N unless noted).

    ``reward`` is red's total, ``terms`` each of its parts (``REWARD_TERMS``); ``hits``
    (N, 2) the hits each side scored during the decision; ``outcome`` 0 ongoing, 1 red win,
    2 blue win, 3 draw; ``end_reason`` an index into ``DogfightCore.END_REASONS``;
    ``terminated`` / ``truncated`` are True only on the decision that ends a round
    (truncated = the time limit); ``range_m``, ``ata_deg`` (N, 2) and ``aa_deg`` (N, 2,
    each side's own view) describe the true posture after the decision. Rounds already over
    before the decision report reward 0, no hits, both flags False and their final outcome.

    The arrays are views of three blocks the kernel fills (``floats``, ``ints``, ``flags``,
    layouts ``F_*``, ``I_*``, ``B_*`` of :mod:`envs.layout`), made on access: a step
    then costs no more than the views its caller reads.
    """

    floats: np.ndarray
    ints: np.ndarray
    flags: np.ndarray

    @property
    def reward(self) -> np.ndarray:
        return self.floats[layout.F_REWARD]

    @property
    def terms(self) -> dict[str, np.ndarray]:
        rows = self.floats[layout.F_TERMS : layout.F_TERMS + layout.N_REWARD_TERMS]
        return dict(zip(REWARD_TERMS, rows, strict=True))

    @property
    def hits(self) -> np.ndarray:
        return self.ints[layout.I_HITS : layout.I_HITS + 2].T

    @property
    def outcome(self) -> np.ndarray:
        return self.ints[layout.I_OUTCOME]

    @property
    def end_reason(self) -> np.ndarray:
        return self.ints[layout.I_REASON]

    @property
    def terminated(self) -> np.ndarray:
        return self.flags[layout.B_TERMINATED]

    @property
    def truncated(self) -> np.ndarray:
        return self.flags[layout.B_TRUNCATED]

    @property
    def range_m(self) -> np.ndarray:
        return self.floats[layout.F_RANGE]

    @property
    def ata_deg(self) -> np.ndarray:
        return self.floats[layout.F_ATA : layout.F_ATA + 2].T

    @property
    def aa_deg(self) -> np.ndarray:
        return self.floats[layout.F_AA : layout.F_AA + 2].T


class DogfightCore:
    """N rounds of the 1v1 game (red = side 0, blue = side 1) stepped together.

    Args:
        scenario: a :class:`~envs.scenario.Scenario`, or a scenario name or path.
        n_rounds: number of rounds played side by side.
        backend: ``"numba"`` (compiled kernels) or ``"python"`` (the same rules
            interpreted, on :mod:`envs.dynamics_reference`; the honest baseline).
        seed: seeds the rounds that :meth:`reset` is asked to reset without seeds.
        aircraft: limits to fly with; by default the scenario's ``aircraft`` config.

    The arrays ``state`` (N, 2, 7), ``health`` (N, 2), ``time_s``, ``done``, ``outcome``
    and ``end_reason`` (N,) are the core's own storage, exposed without copying: read
    them freely, copy what must outlive the next step.

    Example::

        core = DogfightCore("fig9a", n_rounds=8)
        core.reset(seeds=100)                      # rounds seeded 100..107
        while not core.done.all():
            red = policy(core.observation(0))      # (8,) actions 0..6
            blue = opponent.act(core, 1)
            result = core.step(red, blue)          # result.reward, result.terms["r_a"], ...
    """

    END_REASONS: tuple[str, ...] = END_REASONS
    OUTCOME_NAMES: tuple[str, ...] = OUTCOME_NAMES
    REWARD_TERMS: tuple[str, ...] = REWARD_TERMS

    def __init__(
        self,
        scenario: Scenario | str | os.PathLike[str],
        n_rounds: int = 1,
        backend: str = "numba",
        seed: int | None = None,
        aircraft: AircraftLimits | None = None,
    ) -> None:
        if not isinstance(scenario, Scenario):
            scenario = load_scenario(scenario)
        if backend not in BACKENDS:
            raise ValueError(f"backend must be one of {list(BACKENDS)}, got {backend!r}")
        if isinstance(n_rounds, bool) or int(n_rounds) != n_rounds or n_rounds < 1:
            raise ValueError(f"n_rounds must be a positive integer, got {n_rounds!r}")
        self.scenario = scenario
        self.n_rounds = n = int(n_rounds)
        self.backend = backend
        self.limits = (
            aircraft if aircraft is not None else load_aircraft(aircraft_source(scenario.aircraft))
        )
        self.physics_steps_per_decision = scenario.timing.physics_steps_per_decision
        self.decision_period_s = scenario.timing.decision_period_s
        self.physics_dt_s = scenario.timing.physics_dt_s
        self._kernels = ck.build_kernels(jit=backend == "numba")
        self._params = ck.pack_params(scenario, self.limits)
        self._scales = observation_scales(scenario.observation, self.limits.hard_deck_m)
        self._seed_source = np.random.default_rng(seed)

        slots = latency_steps(scenario.sensors, self.physics_dt_s) + 1
        self._state = np.zeros((n, 2, STATE_SIZE))
        self._sensed = np.zeros((n, 2, STATE_SIZE))
        self._clock = np.zeros((n, layout.K_SIZE))
        self._counters = np.zeros((n, layout.C_SIZE), dtype=np.int64)
        self._done = np.zeros(n, dtype=np.bool_)
        self._rng = np.zeros(n, dtype=np.uint64)  # seeded by reset()
        self._history = np.zeros((n, slots, 2, STATE_SIZE))
        self._all = np.ones(n, dtype=np.bool_)

        self._health = self._counters[:, layout.C_HEALTH : layout.C_HEALTH + 2]
        self._time = self._clock[:, layout.K_TIME]
        self._outcome = self._counters[:, layout.C_OUTCOME]
        self._end_reason = self._counters[:, layout.C_REASON]
        self._sensed_views = (self._sensed[:, RED], self._sensed[:, BLUE])
        self.reset()

    # ------------------------------------------------------------------ state access
    @property
    def state(self) -> np.ndarray:
        """True states ``(N, 2, 7)``; writable (use :meth:`set_state` to keep sensors in step)."""
        return self._state

    @property
    def health(self) -> np.ndarray:
        """Health ``(N, 2)``, int64."""
        return self._health

    @property
    def time_s(self) -> np.ndarray:
        """Game time of each round (s)."""
        return self._time

    @property
    def done(self) -> np.ndarray:
        """True for rounds that are over (they no longer advance until reset)."""
        return self._done

    @property
    def outcome(self) -> np.ndarray:
        """Current outcome code of each round (0 while it goes on)."""
        return self._outcome

    @property
    def end_reason(self) -> np.ndarray:
        """Current end-reason code of each round (index into ``END_REASONS``)."""
        return self._end_reason

    @property
    def last_hit_time_s(self) -> np.ndarray:
        """``(N, 2)`` game time of each side's latest hit, -1 before its first."""
        return self._clock[:, layout.K_LAST_HIT : layout.K_LAST_HIT + 2]

    def sensed(self, side: int) -> np.ndarray:
        """``(N, 7)`` view of ``side``'s latest sensor frame of its opponent (do not write)."""
        return self._sensed_views[side]

    def observation(self, side: int) -> np.ndarray:
        """``(N, 14)`` float32 view of ``side`` (itself in the "r" slots, or the egocentric
        view when the scenario's ``observation.kind`` says so); a fresh array."""
        if side not in (RED, BLUE):
            raise ValueError(f"side must be 0 (red) or 1 (blue), got {side!r}")
        out = np.empty((self.n_rounds, OBS_SIZE), dtype=np.float32)
        self._kernels.observe_batch(self._state, self._sensed, side, self._scales, out)
        return out

    # ------------------------------------------------------------------ control
    def reset(
        self,
        seeds: int | Sequence[int] | np.ndarray | None = None,
        mask: np.ndarray | None = None,
    ) -> None:
        """Start the chosen rounds afresh (all when ``mask`` is None).

        ``seeds``: None draws fresh seeds from the core's own generator; an int ``s`` seeds
        the chosen rounds ``s, s + 1, ...`` in round order; a sequence gives one seed per
        chosen round, or one per round of the core (then only the chosen ones are used).
        """
        chosen = self._all if mask is None else np.asarray(mask, dtype=np.bool_)
        if chosen.shape != (self.n_rounds,):
            raise ValueError(f"mask must have shape ({self.n_rounds},), got {chosen.shape}")
        count = int(chosen.sum())
        if count == 0:
            return
        if seeds is None:
            round_seeds = self._seed_source.integers(0, 2**63, size=count)
        elif np.isscalar(seeds):
            round_seeds = int(seeds) + np.arange(count)
        else:
            given = np.asarray(seeds).ravel()
            if given.shape[0] == count:
                round_seeds = given
            elif given.shape[0] == self.n_rounds:
                round_seeds = given[chosen]
            else:
                raise ValueError(
                    f"seeds must give one seed per reset round ({count}) or per round "
                    f"({self.n_rounds}), got {given.shape[0]}"
                )
        self._rng[chosen] = seed_states(round_seeds)
        self._call(
            self._kernels.reset_rounds,
            self._params,
            chosen,
            self._state,
            self._sensed,
            self._clock,
            self._counters,
            self._done,
            self._rng,
            self._history,
        )

    def step(self, red_action: Any, blue_action: Any) -> StepResult:
        """Fly one decision in every round still going, with these actions (0..6 each)."""
        red = self._actions(red_action, "red_action")
        blue = self._actions(blue_action, "blue_action")
        n = self.n_rounds
        out_f = np.empty((layout.F_SIZE, n))
        out_i = np.empty((layout.I_SIZE, n), dtype=np.int64)
        out_b = np.empty((layout.B_SIZE, n), dtype=np.bool_)
        try:
            self._call(
                self._kernels.decision_step,
                self._params,
                red,
                blue,
                self._state,
                self._sensed,
                self._clock,
                self._counters,
                self._done,
                self._rng,
                self._history,
                out_f,
                out_i,
                out_b,
            )
        except ValueError as error:
            raise ValueError(
                f"actions must be manoeuvres {_ACTION_RANGE}: red_action={red.tolist()}, "
                f"blue_action={blue.tolist()} ({error})"
            ) from None
        return StepResult(out_f, out_i, out_b)

    def set_state(self, states: np.ndarray, mask: np.ndarray | None = None) -> None:
        """Place the aircraft of the chosen rounds at ``states`` ((N, 2, 7) or (2, 7)).

        Sensor frames and the latency buffer restart from the new states (noise-free); time,
        health and weapon timers are kept. For constructed situations in tests and tools.
        """
        chosen = self._all if mask is None else np.asarray(mask, dtype=np.bool_)
        new = np.broadcast_to(np.asarray(states, dtype=np.float64), self._state.shape)
        self._state[chosen] = new[chosen]
        self._history[chosen] = self._state[chosen][:, None]
        self._sensed[chosen, RED] = self._state[chosen, BLUE]
        self._sensed[chosen, BLUE] = self._state[chosen, RED]

    def snapshot(self, index: int = 0) -> dict[str, Any]:
        """Copies of round ``index``'s public status (e.g. one Tacview frame per decision)."""
        return {
            "time_s": float(self._time[index]),
            "state": self._state[index].copy(),
            "sensed": self._sensed[index].copy(),
            "health": self._health[index].copy(),
            "last_hit_time_s": self.last_hit_time_s[index].copy(),
            "done": bool(self._done[index]),
            "outcome": OUTCOME_NAMES[int(self._outcome[index])],
            "end_reason": END_REASONS[int(self._end_reason[index])],
        }

    # ------------------------------------------------------------------ internals
    def _actions(self, actions: Any, name: str) -> np.ndarray:
        array = np.asarray(actions)
        if array.dtype != np.int64:
            if array.dtype.kind not in "iu":
                raise ValueError(
                    f"{name} must hold integers {_ACTION_RANGE}, got dtype {array.dtype}"
                )
            array = array.astype(np.int64)
        if array.shape != (self.n_rounds,):
            array = array.reshape(-1)
            if array.shape != (self.n_rounds,):
                raise ValueError(f"{name} must have shape ({self.n_rounds},), got {array.shape}")
        return array  # the kernel checks the range 0..6 before it changes anything

    def _call(self, kernel: Any, *args: Any) -> None:
        if self._kernels.jit:
            kernel(*args)
            return
        # Interpreted splitmix64 on numpy uint64 wraps on purpose; silence the warning.
        with np.errstate(over="ignore"):
            kernel(*args)
