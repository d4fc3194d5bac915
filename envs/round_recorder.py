"""Records one round of a :class:`~envs.core.DogfightCore` as a Tacview ``RoundRecord``.

One frame per decision (the state after it), plus the round's events: each hit at the time
the core stamped it, and how the round ended (a kill names its shooter, a crash has none).
Two hits by one side within one decision (only possible when dwell + cooldown < the decision
period) both carry the time of the later one.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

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


def step_events(core: DogfightCore, result: StepResult, index: int = 0) -> list[RoundEvent]:
    """The events of round ``index`` during the decision that produced ``result``."""
    events: list[RoundEvent] = []
    hits = result.hits[index]
    for side in (0, 1):
        for _ in range(int(hits[side])):
            events.append(
                RoundEvent(float(core.last_hit_time_s[index, side]), "hit", side, 1 - side)
            )
    if not (result.terminated[index] or result.truncated[index]):
        return events
    t = float(core.time_s[index])
    reason = int(result.end_reason[index])
    outcome = int(result.outcome[index])
    if reason in (REASON_KILL, REASON_CRASH) and outcome in (RED_WIN, BLUE_WIN):
        loser = 0 if outcome == BLUE_WIN else 1
        if reason == REASON_KILL:
            events.append(RoundEvent(t, "kill", 1 - loser, loser))
        else:
            events.append(RoundEvent(t, "crash", -1, loser))
    elif reason in (REASON_BOTH_CRASHED, REASON_MUTUAL_KILL):
        deck = core.limits.hard_deck_m
        for side in (0, 1):
            if core.health[index, side] <= 0:
                events.append(RoundEvent(t, "kill", 1 - side, side))
            elif core.state[index, side, 2] < deck:
                events.append(RoundEvent(t, "crash", -1, side))
    return events


class RoundRecorder:
    """Collects frames and events of round ``index``; :meth:`record` builds the RoundRecord."""

    def __init__(self, core: DogfightCore, index: int = 0) -> None:
        self.core = core
        self.index = index
        self.restart()

    def restart(self) -> None:
        """Start a new record from the round's current status (call after ``core.reset``)."""
        self._times = [float(self.core.time_s[self.index])]
        self._states = [self.core.state[self.index].copy()]
        self._health = [self.core.health[self.index].copy()]
        self._events: list[RoundEvent] = []

    def add(self, result: StepResult) -> None:
        """Append the frame and events of the decision that produced ``result``."""
        self._times.append(float(self.core.time_s[self.index]))
        self._states.append(self.core.state[self.index].copy())
        self._health.append(self.core.health[self.index].copy())
        self._events.extend(step_events(self.core, result, self.index))

    def record(self) -> RoundRecord:
        return RoundRecord(
            times=np.array(self._times),
            states=np.array(self._states),
            health=np.array(self._health),
            events=list(self._events),
        )
