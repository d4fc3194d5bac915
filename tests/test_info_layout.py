"""The info layer's fast path reads the core's output blocks with the core's own layout."""

from __future__ import annotations

import numpy as np

from envs import core_kernels as ck
from envs import info
from envs.core import DogfightCore
from envs.outcomes import END_REASONS


def test_block_rows_match_the_core_kernels() -> None:
    assert (info._F_TERMS, info._F_RANGE, info._F_ATA, info._F_AA) == (
        ck.F_TERMS,
        ck.F_RANGE,
        ck.F_ATA,
        ck.F_AA,
    )
    assert (info._I_HITS, info._I_OUTCOME, info._I_REASON) == (ck.I_HITS, ck.I_OUTCOME, ck.I_REASON)
    assert tuple(END_REASONS) == info._END_REASON_STR


def test_step_info_equals_the_view_path_for_both_sides() -> None:
    core = DogfightCore("fig9a", n_rounds=2)
    core.reset(seeds=[1, 2])
    actions = np.random.default_rng(0).integers(0, 7, size=(30, 2, 2))
    for red, blue in actions:
        result = core.step(red, blue)
        for index in range(2):
            for side in (info.RED, info.BLUE):
                fast = info.step_info(core, result, index, 3, side)
                slow = info._step_info_from_views(core, result, index, 3, side)
                assert fast == slow
                assert [type(v) for v in fast.values()] == [type(v) for v in slow.values()]


def test_single_env_reads_reward_and_flags_from_the_core_layout() -> None:
    from envs import dogfight_env

    assert dogfight_env.F_REWARD == ck.F_REWARD
    assert (ck.B_TERMINATED, ck.B_TRUNCATED, ck.B_SIZE) == (0, 1, 2)
