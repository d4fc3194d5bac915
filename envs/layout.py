"""The one definition of every size, name and array index that the game's modules share.

Actions, the aircraft state, the observation, the reward terms and the rows of the game
core's blocks are defined here and nowhere else; the kernels, the envs, the info builder and
the benchmarks import them. The module imports nothing (no numba, numpy, gymnasium or torch),
so anything may import it cheaply; numba kernels read its ints as compile-time constants.
"""

from __future__ import annotations

# ---- sides ------------------------------------------------------------------------------
RED = 0
BLUE = 1

# ---- actions: the 7 basic manoeuvres of the paper's Fig. 4 (envs.maneuvers) -------------
STEADY = 0  # all channels trimmed
NZ_MAX = 1  # pull to the maximum normal load factor
NZ_MIN = 2  # push to the minimum normal load factor
NX_MAX = 3  # full axial acceleration
NX_MIN = 4  # full axial deceleration
ROLL_RIGHT = 5  # roll right at the maximum rate
ROLL_LEFT = 6  # roll left at the maximum rate
MANEUVER_NAMES: tuple[str, ...] = (
    "steady", "nz_max", "nz_min", "nx_max", "nx_min", "roll_right", "roll_left",
)  # fmt: skip
N_ACTIONS = len(MANEUVER_NAMES)

# ---- aircraft state float64[STATE_SIZE] (envs.dynamics) ---------------------------------
X = 0  # north (m)
Y = 1  # east (m)
H = 2  # altitude, up (m)
V = 3  # speed (m/s)
GAMMA = 4  # flight-path angle (rad)
PSI = 5  # heading, 0 = north, clockwise positive (rad)
MU = 6  # bank, positive = right wing down (rad)
STATE_SIZE = 7

# ---- observation float32[OBS_SIZE] of one side (envs.observation) -----------------------
# "r" is the observing side, "b" its opponent.
OBS_NAMES: tuple[str, ...] = (
    "v_r", "v_b", "x_r", "y_r", "h_r", "x_b", "y_b", "h_b",
    "aa_r", "aa_b", "ata_r", "ata_b", "dh", "hca",
)  # fmt: skip
(
    OBS_V_R, OBS_V_B, OBS_X_R, OBS_Y_R, OBS_H_R, OBS_X_B, OBS_Y_B, OBS_H_B,
    OBS_AA_R, OBS_AA_B, OBS_ATA_R, OBS_ATA_B, OBS_DH, OBS_HCA,
) = range(len(OBS_NAMES))  # fmt: skip
OBS_SIZE = len(OBS_NAMES)
# The entries that are angles mapped from [0, pi] onto [-1, 1].
OBS_ANGLE_ENTRIES: tuple[int, ...] = (OBS_AA_R, OBS_AA_B, OBS_ATA_R, OBS_ATA_B, OBS_HCA)

# The egocentric view (``observation.kind: egocentric``): own attitude, and the opponent in
# own axes (forward, right wing, down), so that left and right, upright and inverted differ.
EGO_NAMES: tuple[str, ...] = (
    "v_own", "sin_gamma", "cos_gamma", "sin_bank", "cos_bank",
    "los_forward", "los_right", "los_down",
    "v_opp_forward", "v_opp_right", "v_opp_down",
    "range", "closure", "height_above_deck",
)  # fmt: skip
(
    EGO_V, EGO_SIN_GAMMA, EGO_COS_GAMMA, EGO_SIN_BANK, EGO_COS_BANK,
    EGO_LOS_F, EGO_LOS_R, EGO_LOS_D, EGO_VOPP_F, EGO_VOPP_R, EGO_VOPP_D,
    EGO_RANGE, EGO_CLOSURE, EGO_HEIGHT,
) = range(len(EGO_NAMES))  # fmt: skip
# Entries bounded to [-1, 1] exactly: sines, cosines and the unit line of sight.
EGO_UNIT_ENTRIES: tuple[int, ...] = tuple(range(EGO_SIN_GAMMA, EGO_LOS_D + 1))
# Both views have the same size, so the spaces and buffers of every algorithm agree.
assert len(EGO_NAMES) == OBS_SIZE
OBSERVATION_KINDS: tuple[str, ...] = ("paper", "egocentric")

# ---- red's reward terms per decision (envs.reward) --------------------------------------
REWARD_TERMS: tuple[str, ...] = ("r_env", "r_a", "r_d", "r_v", "r_blood", "r_shape")
TERM_ENV, TERM_A, TERM_D, TERM_V, TERM_BLOOD, TERM_SHAPE = range(len(REWARD_TERMS))
N_REWARD_TERMS = len(REWARD_TERMS)

# ---- the game core's blocks (envs.core_kernels); pairs are (red, blue) ------------------
# Per-round clock, float64 (N, K_SIZE).
K_TIME = 0
K_NEXT_FRAME = 1  # red, blue: time left to the next sensor frame
K_LAST_HIT = 3  # red, blue: game time of the side's latest hit (-1 before any)
K_SIZE = 5

# Per-round counters, int64 (N, C_SIZE).
C_HEALTH = 0  # red, blue
C_DWELL = 2  # red, blue: consecutive physics steps with the opponent in the zone
C_COOLDOWN = 4  # red, blue: physics steps left before the weapon is ready again
C_STEP = 6  # physics steps since reset (indexes the latency ring buffer)
C_OUTCOME = 7
C_REASON = 8
C_SIZE = 9

# Outputs of one decision: floats (F_SIZE, N), ints (I_SIZE, N), flags (B_SIZE, N).
F_REWARD = 0  # red's total reward
F_TERMS = 1  # its terms, REWARD_TERMS order
F_RANGE = F_TERMS + N_REWARD_TERMS
F_ATA = F_RANGE + 1  # red, blue
F_AA = F_ATA + 2  # red, blue
F_SIZE = F_AA + 2
I_HITS = 0  # red, blue
I_OUTCOME = 2
I_REASON = 3
I_SIZE = 4
B_TERMINATED = 0
B_TRUNCATED = 1
B_SIZE = 2
