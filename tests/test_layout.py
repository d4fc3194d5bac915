"""``envs.layout`` is numba-free, its blocks are consistent and the APIs are sized by it."""

from __future__ import annotations

import ast
import inspect
import subprocess
import sys

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the env ids)
from envs import layout
from envs.core import DogfightCore
from envs.goal_env import DogfightGoalEnv
from envs.parallel_env import DogfightParallelEnv
from envs.vector_env import DogfightVectorEnv


def test_layout_imports_nothing() -> None:
    tree = ast.parse(inspect.getsource(layout))
    imported = [
        node.module if isinstance(node, ast.ImportFrom) else alias.name
        for node in ast.walk(tree)
        if isinstance(node, ast.Import | ast.ImportFrom)
        for alias in node.names
    ]
    assert imported == ["__future__"]
    check = "import sys, envs.layout; print(sorted({'numba', 'torch'} & set(sys.modules)))"
    done = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


# Rows each entry of a block takes: pairs are (red, blue); F_TERMS holds every reward term.
_WIDTHS = {
    "K": {"K_TIME": 1, "K_NEXT_FRAME": 2, "K_LAST_HIT": 2},
    "C": {"C_HEALTH": 2, "C_DWELL": 2, "C_COOLDOWN": 2, "C_STEP": 1, "C_OUTCOME": 1,
          "C_REASON": 1},
    "F": {"F_REWARD": 1, "F_TERMS": layout.N_REWARD_TERMS, "F_RANGE": 1, "F_ATA": 2, "F_AA": 2},
    "I": {"I_HITS": 2, "I_OUTCOME": 1, "I_REASON": 1},
    "B": {"B_TERMINATED": 1, "B_TRUNCATED": 1},
}  # fmt: skip


def test_each_block_is_tiled_by_its_rows_without_overlap() -> None:
    for block, widths in _WIDTHS.items():
        named = {n for n in vars(layout) if n.startswith(f"{block}_") and n != f"{block}_SIZE"}
        assert named == set(widths), block
        starts = {name: getattr(layout, name) for name in widths}
        rows = sorted(r for n, w in widths.items() for r in range(starts[n], starts[n] + w))
        assert rows == list(range(getattr(layout, f"{block}_SIZE"))), block


def test_names_match_their_sizes() -> None:
    assert len(layout.MANEUVER_NAMES) == layout.N_ACTIONS
    names = ("STEADY", "NZ_MAX", "NZ_MIN", "NX_MAX", "NX_MIN", "ROLL_RIGHT", "ROLL_LEFT")
    assert [getattr(layout, n) for n in names] == list(range(layout.N_ACTIONS))
    assert [getattr(layout, f"OBS_{n.upper()}") for n in layout.OBS_NAMES] == list(
        range(layout.OBS_SIZE)
    )
    state = ("X", "Y", "H", "V", "GAMMA", "PSI", "MU")
    assert [getattr(layout, n) for n in state] == list(range(layout.STATE_SIZE))
    assert len(set(layout.REWARD_TERMS)) == layout.N_REWARD_TERMS


def test_reward_term_indices_follow_the_names() -> None:
    order = (layout.TERM_ENV, layout.TERM_A, layout.TERM_D, layout.TERM_V, layout.TERM_BLOOD,
             layout.TERM_SHAPE)  # fmt: skip
    assert [layout.REWARD_TERMS[i] for i in order] == ["r_env", "r_a", "r_d", "r_v",
                                                        "r_blood", "r_shape"]


def test_spaces_and_arrays_are_sized_by_the_layout() -> None:
    env = gym.make("TZSG3D-v0", scenario="fig9c", opponent="expert")
    assert env.observation_space.shape == (layout.OBS_SIZE,)
    assert env.action_space == gym.spaces.Discrete(layout.N_ACTIONS)
    angles = list(layout.OBS_ANGLE_ENTRIES)
    others = sorted(set(range(layout.OBS_SIZE)) - set(angles))
    np.testing.assert_array_equal(env.observation_space.low[angles], -1.0)
    assert np.isinf(env.observation_space.low[others]).all()
    observation, info = env.reset(seed=1)
    assert observation.shape == (layout.OBS_SIZE,)
    assert set(layout.REWARD_TERMS) <= set(info)

    vector = DogfightVectorEnv(num_envs=3)
    assert vector.single_observation_space.shape == (layout.OBS_SIZE,)
    assert vector.single_action_space == gym.spaces.Discrete(layout.N_ACTIONS)
    pz = DogfightParallelEnv()
    for agent in pz.possible_agents:
        assert pz.observation_space(agent).shape == (layout.OBS_SIZE,)
        assert pz.action_space(agent) == gym.spaces.Discrete(layout.N_ACTIONS)
    goal = DogfightGoalEnv()
    assert goal.observation_space["observation"].shape == (layout.OBS_SIZE,)

    core = DogfightCore("fig9c", n_rounds=2)
    assert core.state.shape == (2, 2, layout.STATE_SIZE)
    assert core.observation(layout.BLUE).shape == (2, layout.OBS_SIZE)
    last = np.full(2, layout.N_ACTIONS - 1)
    result = core.step(last, last)
    assert result.floats.shape == (layout.F_SIZE, 2)
    assert result.ints.shape == (layout.I_SIZE, 2)
    assert result.flags.shape == (layout.B_SIZE, 2)
    assert tuple(result.terms) == layout.REWARD_TERMS
    terms = result.terms
    np.testing.assert_allclose(terms["r_env"] + terms["r_shape"], result.reward)
