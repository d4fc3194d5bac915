"""Records one round of a :class:`~envs.core.DogfightCore` as a Tacview ``RoundRecord``.

The one recorder every API uses (gymnasium env, ``bench play``, tests). Frames: the core
exposes only the states after each decision, which at 1 Hz make a 9 g turn a polygon of
350 m sides. An aircraft's path over a decision depends only on its own state at the start
and the manoeuvre it flew (sensors and weapons never steer it), so :func:`refly_decision`
re-flies each aircraft from its start-of-decision state with the kernels the core flies
(:func:`envs.maneuvers.frame_law_step` on a carried velocity frame) and samples it every few
physics steps: ``frame_rate_hz`` (default 10) frames per second, the decision's last frame
being the core's own state. A round that ends mid-decision (kill, crash) ends its frames at
the core's end time. Without the actions flown only the decision's end frame is kept.

Events: each hit at the time the core stamped it; a kill at the time of the hit that took
the last health point (the core ends the round on that physics step) and listed after that
hit; a crash at the end of the round, with no shooter. Two hits by one side within one
decision (only possible when dwell + cooldown < the decision period) both carry the time of
the later one, and the health of the sub-decision frames steps down at those times.
"""

from __future__ import annotations

import math
import sys
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit

from envs import aircraft, dynamics, maneuvers
from envs.dynamics import (
    FRAME_SIZE,
    GAMMA,
    MU,
    PSI,
    STATE_SIZE,
    G,
    angles_from_frame,
    frame_from_angles,
)
from envs.kernel_cache import refresh_stale_caches
from envs.maneuvers import frame_law_step, maneuver_setpoints
from envs.outcomes import (
    BLUE_WIN,
    REASON_BOTH_CRASHED,
    REASON_CRASH,
    REASON_KILL,
    REASON_MUTUAL_KILL,
    RED_WIN,
)
from envs.tacview import RoundEvent, RoundRecord

if TYPE_CHECKING:
    from envs.core import DogfightCore, StepResult

DEFAULT_FRAME_RATE_HZ = 10.0
_TIME_TOLERANCE_S = 1e-9  # a hit stamped at a frame's time is in that frame


@njit(cache=True, fastmath=False)
def refly_decision(
    state: np.ndarray,
    action: int,
    steps: int,
    every: int,
    limits: np.ndarray,
    dt: float,
    g: float = G,
) -> np.ndarray:
    """States of one aircraft every ``every`` physics steps of manoeuvre ``action``.

    Flies ``steps`` physics steps from ``state`` (untouched) the way the core does, and
    returns ``(ceil(steps / every), 7)`` states: after steps ``every, 2 every, ...`` and,
    when ``every`` does not divide ``steps``, after the last step too.
    """
    flying = state.copy()
    frame = np.empty(FRAME_SIZE)
    frame_from_angles(flying[GAMMA], flying[PSI], flying[MU], frame)
    nx_set, nz_set, p_set = maneuver_setpoints(action, limits)
    out = np.empty(((steps + every - 1) // every, STATE_SIZE))
    row = 0
    for step in range(1, steps + 1):
        frame_law_step(flying, frame, nx_set, nz_set, p_set, limits, dt, g)
        if step % every == 0 or step == steps:
            for k in range(STATE_SIZE):
                out[row, k] = flying[k]
            angles_from_frame(frame, out[row])  # near vertical the heading is kept, as in core
            row += 1
    return out


def steps_per_frame(frame_rate_hz: float, physics_dt_s: float, steps_per_decision: int) -> int:
    """Physics steps between two frames at ``frame_rate_hz``; a ValueError names good rates."""
    per_decision = int(steps_per_decision)
    dt = float(physics_dt_s)
    allowed = [1.0 / (k * dt) for k in range(1, per_decision + 1) if per_decision % k == 0]
    rate = float(frame_rate_hz)
    every = round(1.0 / (rate * dt)) if rate > 0.0 and math.isfinite(rate) else 0
    if every < 1 or per_decision % every or abs(every * rate * dt - 1.0) > 1e-6:
        names = ", ".join(f"{allowed_rate:g}" for allowed_rate in sorted(allowed))
        raise ValueError(
            f"frame_rate_hz must split each decision into whole physics steps; allowed: "
            f"{names}; got {frame_rate_hz!r}"
        )
    return every


def _action_of(actions: Any, index: int) -> int:
    """Round ``index``'s action from an (N,) array or a scalar."""
    flat = np.asarray(actions).reshape(-1)
    return int(flat[index] if flat.shape[0] > 1 else flat[0])


def step_events(core: DogfightCore, result: StepResult, index: int = 0) -> list[RoundEvent]:
    """The events of round ``index`` during the decision that produced ``result``."""
    events: list[RoundEvent] = []
    hits = result.hits[index]
    last_hit = core.last_hit_time_s[index]
    for side in (0, 1):
        for _ in range(int(hits[side])):
            events.append(RoundEvent(float(last_hit[side]), "hit", side, 1 - side))
    if not (result.terminated[index] or result.truncated[index]):
        return events
    t = float(core.time_s[index])
    reason = int(result.end_reason[index])
    outcome = int(result.outcome[index])
    losers: tuple[int, ...] = ()
    if reason in (REASON_KILL, REASON_CRASH) and outcome in (RED_WIN, BLUE_WIN):
        losers = (0 if outcome == BLUE_WIN else 1,)
    elif reason in (REASON_BOTH_CRASHED, REASON_MUTUAL_KILL):
        losers = (0, 1)
    deck = core.limits.hard_deck_m
    for side in losers:
        if core.health[index, side] <= 0:  # shot down: at the killing hit
            events.append(RoundEvent(float(last_hit[1 - side]), "kill", 1 - side, side))
        elif core.state[index, side, 2] < deck:
            events.append(RoundEvent(t, "crash", -1, side))
    return events


class RoundRecorder:
    """Collects frames and events of round ``index``; :meth:`record` builds the RoundRecord.

    Call :meth:`add` after every ``core.step`` with the actions flown, and :meth:`restart`
    after ``core.reset`` or ``core.set_state`` (the re-flight starts from the recorded state).
    Steps after the round ended are ignored, so a batched core may go on for other rounds.
    """

    def __init__(
        self, core: DogfightCore, index: int = 0, frame_rate_hz: float = DEFAULT_FRAME_RATE_HZ
    ) -> None:
        self.core = core
        self.index = index
        self.every = steps_per_frame(
            frame_rate_hz, core.physics_dt_s, core.physics_steps_per_decision
        )
        self.frame_rate_hz = 1.0 / (self.every * core.physics_dt_s)
        self._limits = core.limits.as_array()
        self.restart()

    def restart(self) -> None:
        """Start a new record from the round's current status (call after ``core.reset``)."""
        i = self.index
        self._times = [np.array([self.core.time_s[i]])]  # chunks, one per decision
        self._states = [self.core.state[i][None].copy()]
        self._health = [self.core.health[i][None].copy()]
        self._events: list[RoundEvent] = []
        self._finished = bool(self.core.done[i])

    def add(self, result: StepResult, red_action: Any = None, blue_action: Any = None) -> None:
        """Append the frames and events of the decision that produced ``result``.

        ``red_action`` / ``blue_action``: the manoeuvres flown ((N,) arrays or scalars); with
        both, the decision's path is re-flown at ``frame_rate_hz``, else only its end is kept.
        """
        if self._finished:
            return
        i = self.index
        core = self.core
        dt = core.physics_dt_s
        start_step = round(float(self._times[-1][-1]) / dt)
        steps = round(float(core.time_s[i]) / dt) - start_step
        if steps <= 0:
            return
        events = step_events(core, result, i)
        if red_action is not None and blue_action is not None and steps > self.every:
            start = self._states[-1][-1]
            sides = []
            for side, actions in enumerate((red_action, blue_action)):
                action = _action_of(actions, i)
                sides.append(refly_decision(start[side], action, steps, self.every,
                                            self._limits, dt))
            states = np.stack(sides, axis=1)
            states[-1] = core.state[i]  # the core's own end state (the re-flight equals it)
            times = (start_step + self.every * np.arange(1, len(states) + 1)) * dt
            times[-1] = core.time_s[i]
            health = _health_at(times, self._health[-1][-1], core.health[i], events)
        else:
            times = np.array([core.time_s[i]])
            states = core.state[i][None].copy()
            health = core.health[i][None].copy()
        self._times.append(times)
        self._states.append(states)
        self._health.append(health)
        self._events.extend(events)
        self._finished = bool(result.terminated[i] or result.truncated[i])

    def record(self) -> RoundRecord:
        """The round so far."""
        return RoundRecord(
            times=np.concatenate(self._times),
            states=np.concatenate(self._states),
            health=np.concatenate(self._health),
            events=list(self._events),
        )


def _health_at(
    times: np.ndarray, before: np.ndarray, after: np.ndarray, events: list[RoundEvent]
) -> np.ndarray:
    """``(T, 2)`` health at ``times`` inside a decision: the hits stamped by then taken off."""
    health = np.repeat(before[None], len(times), axis=0)
    for event in events:
        if event.kind == "hit":
            health[times >= event.t - _TIME_TOLERANCE_S, event.target] -= 1
    health[-1] = after
    return np.maximum(health, after)


_THIS = sys.modules[__name__]
refresh_stale_caches("round_recorder", (_THIS,), (_THIS, dynamics, maneuvers, aircraft))
