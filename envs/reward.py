"""Red's reward per decision, docs/reading.md §6 (the paper's Eqs. 11-17), as a numba kernel.

    r = r_env + r_shape,   r_shape = w_a r_a + w_d r_d + w_v r_v + r_blood

- ``r_env``: +r0 when red wins during the decision, -r0 when it loses (crash included).
  ``env_reading: per_hit`` reads Eq. (11) as a zone reward instead: +r0 for each hit red
  scores, -r0 for each it takes, and +-r0 when a side crashes (a kill pays through its hits).
- ``r_a = 1 - (ATA_r + AA_r) / (2 pi)`` at the end of the decision (1 on blue's tail).
- ``r_d = (d_t - d_{t+1}) / (v_r dt)``: closure over the decision, normalised by the
  distance red covers (``v_r`` at the start of the decision). Interpretation: the paper
  prints the fraction upside down; ``distance_reading: printed`` computes it as printed,
  ``(v_r dt) / (d_t - d_{t+1})`` (0 when the range does not change).
- ``r_v``: Eq. (14) on a speed ratio q: 0.1 below 0.6, q - 0.5 up to 1.5, 1 above. The
  default q is red's speed over blue's; ``literal`` uses the printed v_b / v_r.
- ``r_blood = health_r - health_b`` after the decision; ``blood_reading: change`` pays its
  change over the decision instead (+1 for a hit scored, -1 for one taken).
- ``shaping_scale`` multiplies ``w_a r_a + w_d r_d + w_v r_v`` (1: the paper's sum).
- weights ``near`` when the final range is below ``switch_range_m``, else ``far``.

Parameters come packed by :func:`reward_params` (layout ``REW_*``) so the physics loop can
call the kernel without touching Python objects.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from envs.layout import (  # noqa: F401  (REWARD_TERMS: importable from here too)
    REWARD_TERMS,
    TERM_A,
    TERM_BLOOD,
    TERM_D,
    TERM_ENV,
    TERM_SHAPE,
    TERM_V,
)
from envs.outcomes import BLUE_WIN, REASON_CRASH, RED_WIN
from envs.scenario import Reward

REW_R0 = 0
REW_NEAR_A = 1
REW_NEAR_D = 2
REW_NEAR_V = 3
REW_FAR_A = 4
REW_FAR_D = 5
REW_FAR_V = 6
REW_SWITCH_RANGE = 7
REW_LITERAL_SPEED_RATIO = 8
REW_DECISION_S = 9
REW_PRINTED_DISTANCE = 10
REW_PER_HIT = 11
REW_BLOOD_CHANGE = 12
REW_SHAPING_SCALE = 13
N_REWARD_PARAMS = 14


def reward_params(reward: Reward, decision_period_s: float) -> np.ndarray:
    """The reward section of a scenario packed for :func:`red_reward`."""
    params = np.empty(N_REWARD_PARAMS)
    params[REW_R0] = reward.r0
    params[REW_NEAR_A] = reward.near.angle
    params[REW_NEAR_D] = reward.near.distance
    params[REW_NEAR_V] = reward.near.speed
    params[REW_FAR_A] = reward.far.angle
    params[REW_FAR_D] = reward.far.distance
    params[REW_FAR_V] = reward.far.speed
    params[REW_SWITCH_RANGE] = reward.switch_range_m
    params[REW_LITERAL_SPEED_RATIO] = 1.0 if reward.speed_ratio == "literal" else 0.0
    params[REW_DECISION_S] = decision_period_s
    params[REW_PRINTED_DISTANCE] = 1.0 if reward.distance_reading == "printed" else 0.0
    params[REW_PER_HIT] = 1.0 if reward.env_reading == "per_hit" else 0.0
    params[REW_BLOOD_CHANGE] = 1.0 if reward.blood_reading == "change" else 0.0
    params[REW_SHAPING_SCALE] = reward.shaping_scale
    return params


@numba.njit(cache=True)
def speed_reward(ratio: float) -> float:
    """Eq. (14) as a function of the speed ratio."""
    if ratio < 0.6:
        return 0.1
    if ratio > 1.5:
        return 1.0
    return ratio - 0.5


@numba.njit(cache=True)
def red_reward(
    params: np.ndarray,
    outcome: int,
    range_before: float,
    range_after: float,
    red_speed_before: float,
    red_ata: float,
    red_aa: float,
    red_speed: float,
    blue_speed: float,
    red_health: int,
    blue_health: int,
    health_difference_before: int,
    red_hits: int,
    blue_hits: int,
    reason: int,
    terms: np.ndarray,
) -> float:
    """Write the six terms (``REWARD_TERMS`` order) into ``terms``; return the total.

    ``health_difference_before`` is ``health_r - health_b`` at the start of the decision,
    ``red_hits``/``blue_hits`` the hits of the decision, ``reason`` how the round ended.
    """
    r_env = 0.0
    if params[REW_PER_HIT] != 0.0:
        r_env = params[REW_R0] * (red_hits - blue_hits)
        if reason == REASON_CRASH:
            r_env += params[REW_R0] if outcome == RED_WIN else -params[REW_R0]
    elif outcome == RED_WIN:
        r_env = params[REW_R0]
    elif outcome == BLUE_WIN:
        r_env = -params[REW_R0]
    r_a = 1.0 - (red_ata + red_aa) / (2.0 * math.pi)
    covered = red_speed_before * params[REW_DECISION_S]
    closure = range_before - range_after
    if params[REW_PRINTED_DISTANCE] == 0.0:
        r_d = closure / covered
    elif closure != 0.0:
        r_d = covered / closure
    else:
        r_d = 0.0
    if params[REW_LITERAL_SPEED_RATIO] != 0.0:
        r_v = speed_reward(blue_speed / red_speed)
    else:
        r_v = speed_reward(red_speed / blue_speed)
    r_blood = float(red_health - blue_health)
    if params[REW_BLOOD_CHANGE] != 0.0:
        r_blood -= health_difference_before
    if range_after < params[REW_SWITCH_RANGE]:
        w_a = params[REW_NEAR_A]
        w_d = params[REW_NEAR_D]
        w_v = params[REW_NEAR_V]
    else:
        w_a = params[REW_FAR_A]
        w_d = params[REW_FAR_D]
        w_v = params[REW_FAR_V]
    r_shape = params[REW_SHAPING_SCALE] * (w_a * r_a + w_d * r_d + w_v * r_v) + r_blood
    terms[TERM_ENV] = r_env
    terms[TERM_A] = r_a
    terms[TERM_D] = r_d
    terms[TERM_V] = r_v
    terms[TERM_BLOOD] = r_blood
    terms[TERM_SHAPE] = r_shape
    return r_env + r_shape


def normalise_episode_return(
    episode_return: float | np.ndarray, bounds: tuple[float, float]
) -> float | np.ndarray:
    """Fig. 10's normalised return ``(R - low) / (high - low)`` with the config's fixed bounds.

    Fixed bounds, not the range of the runs being plotted, keep numbers comparable between
    runs; a return outside the bounds maps outside [0, 1] rather than being clipped.
    """
    low, high = bounds
    return (np.asarray(episode_return, dtype=np.float64) - low) / (high - low)
