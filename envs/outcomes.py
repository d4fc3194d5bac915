"""How a round stands: outcome codes and end reasons shared by the core and every API."""

from __future__ import annotations

ONGOING = 0
RED_WIN = 1
BLUE_WIN = 2
DRAW = 3
OUTCOME_NAMES: tuple[str, ...] = ("ongoing", "red_win", "blue_win", "draw")

# End reasons (index = code). A "kill" is a side's health reaching 0 by hits, a "crash" a side
# going below the hard deck; when both sides are lost on the same physics step the round is a
# draw, "both_crashed" if both went below the deck and "mutual_kill" otherwise (two last hits,
# or a last hit and a crash, on the same step).
REASON_ONGOING = 0
REASON_KILL = 1
REASON_CRASH = 2
REASON_BOTH_CRASHED = 3
REASON_MUTUAL_KILL = 4
REASON_DISENGAGED = 5
REASON_TIMEOUT = 6
END_REASONS: tuple[str, ...] = (
    "ongoing",
    "kill",
    "crash",
    "both_crashed",
    "mutual_kill",
    "disengaged",
    "timeout",
)
