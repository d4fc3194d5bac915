"""Builds the ``info`` of the public APIs from the core's arrays, from one side's point of view.

Every API (single env, vector env, PettingZoo env) reports the same keys, so that a round
looks the same whichever way it is played:

=================  ==========================================================================
key                meaning
=================  ==========================================================================
``outcome``        ``"ongoing"`` until the last step, then ``"win"``, ``"loss"`` or ``"draw"``
``end_reason``     why the round ended (``core.END_REASONS``; code 0's name while ongoing)
``health``         (own, opponent) health after the step; for red that is (red, blue)
``hits``           (own, opponent) hits scored during this decision
``opponent_action`` the action the opponent flew during this decision; ``-1`` at reset
``range_m``        distance between the aircraft (true states), metres
``ata_deg``        own antenna-train angle to the opponent, degrees
``aa_deg``         aspect angle of the opponent seen from own aircraft, degrees
``time_s``         game time after the step, seconds
``r_env`` ...      every reward term of the step separately (``REWARD_TERMS``), from the
                   side's point of view (blue's terms are red's negated: the game is zero-sum);
                   0 at reset
=================  ==========================================================================
"""

from __future__ import annotations

from typing import Any

import numpy as np

# The sides, the reward terms and the rows of the core's output blocks are envs.layout's
# (numba-free: importing the info layer compiles nothing); RED, BLUE and REWARD_TERMS are
# also read as envs.info.*.
from envs.layout import (
    BLUE,
    F_AA,
    F_ATA,
    F_RANGE,
    F_TERMS,
    I_HITS,
    I_OUTCOME,
    I_REASON,
    RED,
    REWARD_TERMS,
)
from envs.outcomes import BLUE_WIN, DRAW, END_REASONS, ONGOING, RED_WIN

NO_ACTION = -1


def _outcome_names(side: int) -> tuple[str, ...]:
    """The core's outcome codes named from ``side``'s point of view."""
    names = {ONGOING: "ongoing", DRAW: "draw"}
    names[RED_WIN] = "win" if side == RED else "loss"
    names[BLUE_WIN] = "win" if side == BLUE else "loss"
    return tuple(names[code] for code in range(len(names)))


_OUTCOME_STR: tuple[tuple[str, ...], tuple[str, ...]] = (_outcome_names(RED), _outcome_names(BLUE))
OUTCOME_NAMES: tuple[np.ndarray, np.ndarray] = (
    np.array(_OUTCOME_STR[RED]),
    np.array(_OUTCOME_STR[BLUE]),
)
_SIGN = (1.0, -1.0)
_END_REASON_STR: tuple[str, ...] = tuple(str(name) for name in END_REASONS)


def posture(core: Any, side: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Range (m), own ATA (deg) and AA (deg) for every round, from the true states."""
    from envs.geometry import relative_geometry_batch  # numba: imported when first needed

    own = np.ascontiguousarray(core.state[:, side])
    opp = np.ascontiguousarray(core.state[:, 1 - side])
    range_m, ata, aa, _hca = relative_geometry_batch(own, opp)
    return range_m, np.degrees(ata), np.degrees(aa)


def reset_info(core: Any, index: int, side: int = RED) -> dict[str, Any]:
    """The info of round ``index`` right after a reset."""
    range_m, ata_deg, aa_deg = posture(core, side)
    health = core.health[index]
    info: dict[str, Any] = {
        "outcome": "ongoing",
        "end_reason": str(core.END_REASONS[0]),
        "health": (int(health[side]), int(health[1 - side])),
        "hits": (0, 0),
        "opponent_action": NO_ACTION,
        "range_m": float(range_m[index]),
        "ata_deg": float(ata_deg[index]),
        "aa_deg": float(aa_deg[index]),
        "time_s": float(core.time_s[index]),
    }
    for name in REWARD_TERMS:
        info[name] = 0.0
    return info


def step_info(
    core: Any, result: Any, index: int, opponent_action: int, side: int = RED
) -> dict[str, Any]:
    """The info of round ``index`` after ``core.step`` returned ``result``."""
    floats = getattr(result, "floats", None)
    if floats is None:
        return _step_info_from_views(core, result, index, opponent_action, side)
    # One conversion per block of the kernel's outputs (layouts F_*, I_* of envs.layout).
    f = floats[:, index].tolist()
    i = result.ints[:, index].tolist()
    health = core.health[index].tolist()
    other = 1 - side
    info: dict[str, Any] = {
        "outcome": _OUTCOME_STR[side][i[I_OUTCOME]],
        "end_reason": _END_REASON_STR[i[I_REASON]],
        "health": (health[side], health[other]),
        "hits": (i[I_HITS + side], i[I_HITS + other]),
        "opponent_action": int(opponent_action),
        "range_m": f[F_RANGE],
        "ata_deg": f[F_ATA + side],
        "aa_deg": f[F_AA + side],
        "time_s": float(core.time_s[index]),
    }
    if side == RED:
        for k, name in enumerate(REWARD_TERMS):
            info[name] = f[F_TERMS + k]
    else:
        for k, name in enumerate(REWARD_TERMS):
            info[name] = -f[F_TERMS + k]
    return info


def _step_info_from_views(
    core: Any, result: Any, index: int, opponent_action: int, side: int = RED
) -> dict[str, Any]:
    """:func:`step_info` from a result that only has the named views."""
    health = core.health[index]
    hits = result.hits[index]
    sign = _SIGN[side]
    info: dict[str, Any] = {
        "outcome": _OUTCOME_STR[side][int(result.outcome[index])],
        "end_reason": str(core.END_REASONS[int(result.end_reason[index])]),
        "health": (int(health[side]), int(health[1 - side])),
        "hits": (int(hits[side]), int(hits[1 - side])),
        "opponent_action": int(opponent_action),
        "range_m": float(result.range_m[index]),
        "ata_deg": float(result.ata_deg[index, side]),
        "aa_deg": float(result.aa_deg[index, side]),
        "time_s": float(core.time_s[index]),
    }
    terms = result.terms
    for name in REWARD_TERMS:
        info[name] = sign * float(terms[name][index])
    return info


def batch_reset_info(core: Any, side: int = RED) -> dict[str, np.ndarray]:
    """``reset_info`` for every round at once, as a dict of arrays (leading axis = round)."""
    n = core.health.shape[0]
    range_m, ata_deg, aa_deg = posture(core, side)
    info: dict[str, np.ndarray] = {
        "outcome": np.full(n, "ongoing", dtype=OUTCOME_NAMES[side].dtype),
        "end_reason": np.full(n, core.END_REASONS[0], dtype=np.asarray(core.END_REASONS).dtype),
        "health": core.health[:, [side, 1 - side]].astype(np.int64),
        "hits": np.zeros((n, 2), np.int64),
        "opponent_action": np.full(n, NO_ACTION, np.int64),
        "range_m": range_m.astype(np.float64, copy=True),
        "ata_deg": ata_deg.astype(np.float64, copy=True),
        "aa_deg": aa_deg.astype(np.float64, copy=True),
        "time_s": np.array(core.time_s, np.float64),
    }
    for name in REWARD_TERMS:
        info[name] = np.zeros(n, np.float64)
    return info


def batch_step_info(
    core: Any, result: Any, opponent_action: np.ndarray, side: int = RED
) -> dict[str, np.ndarray]:
    """``step_info`` for every round at once, as a dict of arrays (leading axis = round)."""
    order = [side, 1 - side]
    info: dict[str, np.ndarray] = {
        "outcome": OUTCOME_NAMES[side][result.outcome],
        "end_reason": np.asarray(core.END_REASONS)[result.end_reason],
        "health": core.health[:, order].astype(np.int64),
        "hits": np.asarray(result.hits)[:, order].astype(np.int64),
        "opponent_action": np.array(opponent_action, np.int64),
        "range_m": np.array(result.range_m, np.float64),
        "ata_deg": np.array(result.ata_deg[:, side], np.float64),
        "aa_deg": np.array(result.aa_deg[:, side], np.float64),
        "time_s": np.array(core.time_s, np.float64),
    }
    terms = result.terms
    sign = _SIGN[side]
    for name in REWARD_TERMS:
        info[name] = sign * np.asarray(terms[name], np.float64)
    return info


def overwrite_rows(
    info: dict[str, np.ndarray], rows: np.ndarray, source: dict[str, np.ndarray]
) -> None:
    """Copy ``source[key][rows]`` into ``info[key][rows]`` for every key (autoreset rounds)."""
    for key, values in source.items():
        info[key][rows] = values[rows]
