"""The info layer's fast path (reading the core's output blocks) equals its view path."""

from __future__ import annotations

import numpy as np

from envs import info
from envs.core import DogfightCore
from envs.layout import N_ACTIONS


def test_step_info_equals_the_view_path_for_both_sides() -> None:
    core = DogfightCore("fig9a", n_rounds=2)
    core.reset(seeds=[1, 2])
    actions = np.random.default_rng(0).integers(0, N_ACTIONS, size=(30, 2, 2))
    for red, blue in actions:
        result = core.step(red, blue)
        for index in range(2):
            for side in (info.RED, info.BLUE):
                fast = info.step_info(core, result, index, 3, side)
                slow = info._step_info_from_views(core, result, index, 3, side)
                assert fast == slow
                assert [type(v) for v in fast.values()] == [type(v) for v in slow.values()]
