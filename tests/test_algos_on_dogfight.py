"""Every registered algorithm trains on the dogfight itself, with and without the minimax head.

A few thousand decisions each: enough to fill the buffers past ``learning_starts``, run
real gradient steps, finish several rounds (the expert kills or is killed in well under
300 s from fig9c) and act from the trained network afterwards.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

import algos
import envs  # noqa: F401  (registers the gymnasium ids)

STEPS = 2_000

FEED_FORWARD = {"learning_starts": 500, "batch_size": 32, "train_freq": 4}
RECURRENT = {
    "learning_starts": 500,
    "batch_size": 8,
    "train_freq": 8,
    "sequence_length": 16,
    "lstm_hidden_size": 32,
    "fc_before": (32,),
    "fc_after": (32,),
}
HYPERPARAMS = {
    "dqn": FEED_FORWARD,
    "ddqn": FEED_FORWARD,
    "dueling_dqn": FEED_FORWARD,
    "lstm_dqn": RECURRENT,
    "lstm_dqn_her": {**RECURRENT, "replay_buffer_kwargs": {"n_sampled_goal": 2}},
}


def _env(name: str) -> gym.Env:
    env_id = "TZSG3D-Goal-v0" if name == "lstm_dqn_her" else "TZSG3D-v0"
    return gym.make(env_id, scenario="fig9c", opponent="expert")


@pytest.mark.slow
@pytest.mark.parametrize("minimax", [False, True], ids=["plain", "minimax"])
@pytest.mark.parametrize("name", list(algos.ALGOS))
def test_algorithm_trains_on_the_dogfight(name: str, minimax: bool) -> None:
    env = _env(name)
    model = algos.build(name, env, minimax=minimax, seed=0, device="cpu", **HYPERPARAMS[name])
    model.learn(total_timesteps=STEPS)

    assert model.num_timesteps >= STEPS
    assert model._n_updates > 0
    # Rounds ended during training (kills, crashes or disengagements), not only truncations.
    assert len(model.ep_info_buffer) >= 2

    obs, _ = env.reset(seed=1)
    state = None
    episode_start = np.ones((1,), dtype=bool)
    for _ in range(20):
        action, state = model.predict(
            obs, state=state, episode_start=episode_start, deterministic=True
        )
        assert env.action_space.contains(int(action))
        obs, _, terminated, truncated, _ = env.step(int(action))
        episode_start = np.array([terminated or truncated])
        if terminated or truncated:
            obs, _ = env.reset()
    for parameter in model.policy.parameters():
        assert torch.isfinite(parameter).all()
