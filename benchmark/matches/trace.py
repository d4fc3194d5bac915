"""A per-decision table of one round (``bench play --trace``).

What each side flew at every decision and the posture it led to: the manoeuvres, the range,
each side's angles off and aspect, both aircraft's altitude, speed and attitude, health,
hits, and red's reward terms. It answers "why was this round lost" (a chase flown at too low
a speed, a turning fight against an opponent at the speed floor) from a spreadsheet, where
the Tacview file (``--acmi``) shows the same round as a film.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from envs.files import write_file_atomic
from envs.layout import GAMMA, MANEUVER_NAMES, MU, PSI, REWARD_TERMS, H, V, X, Y
from envs.outcomes import END_REASONS, OUTCOME_NAMES

SIDES = ("red", "blue")
STATE_COLUMNS: tuple[tuple[str, int, bool], ...] = (
    ("x_m", X, False), ("y_m", Y, False), ("altitude_m", H, False), ("speed_mps", V, False),
    ("gamma_deg", GAMMA, True), ("heading_deg", PSI, True), ("bank_deg", MU, True),
)  # fmt: skip
"""(column suffix, state index, whether the state holds radians shown in degrees)."""
TRACE_COLUMNS: tuple[str, ...] = (
    "time_s", "red_action", "blue_action", "range_m",
    "red_ata_deg", "red_aa_deg", "blue_ata_deg", "blue_aa_deg",
    *(f"{side}_{name}" for side in SIDES for name, _, _ in STATE_COLUMNS),
    "red_health", "blue_health", "red_hits", "blue_hits",
    *REWARD_TERMS, "reward", "outcome", "end_reason",
)  # fmt: skip


class RoundTrace:
    """Rows of round ``index`` of a core, one per decision it was still being played."""

    def __init__(self, index: int) -> None:
        self.index = int(index)
        self.rows: list[dict[str, Any]] = []

    def add(self, core: Any, result: Any, red_action: Any, blue_action: Any,
            was_done: bool) -> None:
        """Record the decision ``core.step`` just played (nothing if the round was over)."""
        if was_done:
            return
        i = self.index
        state = core.state[i]
        row: dict[str, Any] = {
            "time_s": float(core.time_s[i]),
            "red_action": MANEUVER_NAMES[_action(red_action, i)],
            "blue_action": MANEUVER_NAMES[_action(blue_action, i)],
            "range_m": float(result.range_m[i]),
        }
        for side, name in enumerate(SIDES):
            row[f"{name}_ata_deg"] = float(result.ata_deg[i, side])
            row[f"{name}_aa_deg"] = float(result.aa_deg[i, side])
        for side, name in enumerate(SIDES):
            for column, index, angle in STATE_COLUMNS:
                value = float(state[side, index])
                row[f"{name}_{column}"] = math.degrees(value) if angle else value
        for side, name in enumerate(SIDES):
            row[f"{name}_health"] = int(core.health[i, side])
            row[f"{name}_hits"] = int(result.hits[i, side])
        terms = result.terms
        for term in REWARD_TERMS:
            row[term] = float(terms[term][i])
        row["reward"] = float(result.reward[i])
        row["outcome"] = OUTCOME_NAMES[int(result.outcome[i])]
        row["end_reason"] = END_REASONS[int(result.end_reason[i])]
        self.rows.append(row)

    def frame(self) -> pd.DataFrame:
        """The rows as a table with :data:`TRACE_COLUMNS`."""
        return pd.DataFrame(self.rows, columns=list(TRACE_COLUMNS))


def write_trace(path: Path | str, trace: RoundTrace) -> Path:
    """Write the trace as CSV, atomically."""
    frame = trace.frame()
    return write_file_atomic(path, lambda tmp: frame.to_csv(tmp, index=False))


def _action(actions: Any, index: int) -> int:
    flat = np.asarray(actions).reshape(-1)
    return int(flat[index] if flat.shape[0] > 1 else flat[0])
