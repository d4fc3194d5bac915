"""Recurrent-algorithm benchmarks: LSTM-DQN gradient steps and sequence-buffer memory.

One LSTM-DQN gradient step (sample a batch of sequences, unroll online and target networks,
backward, Adam) at the paper's sizes (batch 512 x sequence 100, 14-dim observations, the
default FC -> LSTM -> FC network) is timed against a bare ``torch.nn.LSTM`` forward + backward
of the same shapes in the same process. Goal: at most 1.2x the bare cost. A second row sets
the step beside the LSTM work no step avoids: that forward + backward plus the target
network's unroll without gradient (about a third of it), so a ratio above 1.2x against the
bare kernel alone can be the floor itself, not overhead. The replay buffer's memory at
1,000,000 transitions is computed from its allocated arrays. Goal: well under 2 GB.

``benchmark.perf.algos`` includes these rows; ``python -m benchmark.perf.recurrent`` prints
them alone.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.utils import get_device

from algos.buffers.her_sequence_buffer import HerSequenceReplayBuffer
from algos.buffers.sequence_buffer import estimate_nbytes
from algos.lstm_dqn import LSTMDQN
from envs.layout import N_ACTIONS
from envs.layout import OBS_SIZE as OBS_DIM

EPISODE_LENGTH = 300  # decisions in a full 300 s round


class _ShapeOnlyEnv(gym.Env):
    """Spaces of the dogfight env, for building the model; never stepped."""

    observation_space = spaces.Box(-1.0, 1.0, (OBS_DIM,), np.float32)
    action_space = spaces.Discrete(N_ACTIONS)

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple:
        return np.zeros(OBS_DIM, np.float32), {}

    def step(self, action: int) -> tuple:
        return np.zeros(OBS_DIM, np.float32), 0.0, False, False, {}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("recurrent algorithms")
    group.add_argument("--lstm-batch", type=int, default=512, help="sequences per batch")
    group.add_argument("--lstm-sequence", type=int, default=100, help="sequence length")
    group.add_argument("--lstm-repeats", type=int, default=3, help="timed gradient steps")
    group.add_argument(
        "--lstm-minimax", action="store_true", help="also time the 7x7 minimax-head step"
    )
    if not any(action.dest == "device" for action in parser._actions):
        parser.add_argument("--device", default="auto", help='"auto", "cpu" or "cuda"')


def _best_time(fn: Callable[[], None], repeats: int, device: th.device) -> float:
    """Fastest of ``repeats`` runs after one warm-up (the least disturbed measurement)."""
    fn()
    times = []
    for _ in range(repeats):
        if device.type == "cuda":
            th.cuda.synchronize()
        start = time.perf_counter()
        fn()
        if device.type == "cuda":
            th.cuda.synchronize()
        times.append(time.perf_counter() - start)
    return min(times)


def _filled_model(batch: int, sequence: int, device: th.device, minimax: bool) -> LSTMDQN:
    model = LSTMDQN(
        "MlpLstmPolicy",
        _ShapeOnlyEnv(),
        sequence_length=sequence,
        batch_size=batch,
        buffer_size=max(4 * batch * sequence, 50_000),
        minimax=minimax,
        seed=0,
        device=device,
    )
    rng = np.random.default_rng(0)
    buffer = model.replay_buffer
    n_steps = max(2 * batch * sequence // 10, 5 * EPISODE_LENGTH)
    infos = [{"opponent_action": 0}]
    for t in range(n_steps):
        obs = rng.uniform(-1, 1, (1, OBS_DIM)).astype(np.float32)
        done = np.array([(t + 1) % EPISODE_LENGTH == 0])
        infos[0]["opponent_action"] = int(rng.integers(N_ACTIONS))
        buffer.add(obs, obs, rng.integers(N_ACTIONS, size=1), rng.normal(size=1), done, infos)
    return model


def _bare_lstm_times(
    batch: int, sequence: int, model: LSTMDQN, repeats: int, device: th.device
) -> tuple[float, float]:
    """Seconds of a bare ``nn.LSTM`` forward + backward, and of a forward without gradient
    over one more step (what a target network's unroll costs), in the kernel's own
    time-major layout."""
    lstm = model.q_net.lstm
    bare = th.nn.LSTM(lstm.input_size, lstm.hidden_size).to(device)
    x = th.randn(sequence + 1, batch, lstm.input_size, device=device)

    def step() -> None:
        bare.zero_grad()
        out, _ = bare(x[:sequence])
        out.sum().backward()

    def target_unroll() -> None:
        with th.no_grad():
            bare(x)

    return _best_time(step, repeats, device), _best_time(target_unroll, repeats, device)


def _train_step_row(
    batch: int, sequence: int, repeats: int, device: th.device, minimax: bool
) -> list[dict[str, Any]]:
    model = _filled_model(batch, sequence, device, minimax)
    model._setup_learn(total_timesteps=1)  # a logger for train()
    step_time = _best_time(lambda: model.train(1, batch), repeats, device)
    sample_time = _best_time(lambda: model.replay_buffer.sample(batch), repeats, device)
    bare_time, target_time = _bare_lstm_times(batch, sequence, model, repeats, device)
    floor_time = bare_time + target_time
    name = "lstm_dqn minimax 7x7" if minimax else "lstm_dqn"
    shape = f"batch {batch} x seq {sequence}, obs {OBS_DIM}, hidden {model.lstm_hidden_size}"
    return [
        {
            "name": f"{name} gradient steps",
            "value": 1.0 / step_time,
            "unit": "steps/s",
            "baseline": 1.0 / bare_time,
            "ratio": bare_time / step_time,
            "goal": ">= 0.83 (a step costs <= 1.2x bare nn.LSTM fwd+bwd)",
            "note": f"{shape}; baseline = bare nn.LSTM fwd+bwd, same shapes, time-major; "
            f"step = {step_time / bare_time:.2f}x bare; {device.type}",
        },
        {
            "name": f"{name} gradient steps against the LSTM floor",
            "value": 1.0 / step_time,
            "unit": "steps/s",
            "baseline": 1.0 / floor_time,
            "ratio": floor_time / step_time,
            "goal": "the FC layers, loss and Adam on top of the LSTM work no step avoids",
            "note": f"baseline = bare fwd+bwd + bare forward without gradient over "
            f"seq {sequence + 1} (the target network's unroll: {target_time / bare_time:.2f}x "
            f"bare); step = {step_time / floor_time:.2f}x floor",
        },
        {
            "name": f"{name} sequence sampling",
            "value": sample_time * 1e3,
            "unit": "ms/batch",
            "baseline": step_time * 1e3,
            "ratio": sample_time / step_time,
            "goal": "small part of a step",
            "note": f"{shape}; baseline = whole gradient step",
        },
    ]


def _memory_rows() -> list[dict[str, Any]]:
    obs_space = _ShapeOnlyEnv.observation_space
    actions = _ShapeOnlyEnv.action_space
    rows = []
    for label, kwargs in (
        ("zero state", {}),
        (
            "stored state (R2D2, fp16, stride 10)",
            {"initial_state": "stored", "lstm_hidden_size": 256, "state_stride": 10},
        ),
    ):
        nbytes = estimate_nbytes(
            1_000_000, obs_space, actions, sequence_length=100,
            n_opponent_actions=N_ACTIONS, **kwargs
        )
        rows.append(
            {
                "name": f"sequence buffer 1e6 transitions, {label}",
                "value": nbytes / 1e6,
                "unit": "MB",
                "baseline": 2000.0,
                "ratio": nbytes / 2e9,
                "goal": "well under 2 GB",
                "note": "14-dim float32 obs, actions + opponent actions, minimax on",
            }
        )
    goal_box = spaces.Box(-np.inf, np.inf, (3,), np.float32)
    goal_space = spaces.Dict(
        {"observation": obs_space, "achieved_goal": goal_box, "desired_goal": goal_box}
    )
    nbytes = estimate_nbytes(
        1_000_000,
        goal_space,
        actions,
        buffer_class=HerSequenceReplayBuffer,
        sequence_length=100,
        n_opponent_actions=N_ACTIONS,
    )
    rows.append(
        {
            "name": "HER sequence buffer 1e6 transitions, zero state",
            "value": nbytes / 1e6,
            "unit": "MB",
            "baseline": 2000.0,
            "ratio": nbytes / 2e9,
            "goal": "well under 2 GB",
            "note": "obs 14 + achieved 3 + desired 3 float32, reward_base, minimax on",
        }
    )
    return rows


def measure(args: argparse.Namespace) -> list[dict[str, Any]]:
    """Benchmark rows: dicts with name, value, unit, baseline, ratio (value / baseline), goal,
    note; ``args`` may lack any of this module's options (their defaults apply)."""
    device = get_device(getattr(args, "device", "auto"))
    batch = int(getattr(args, "lstm_batch", 512))
    sequence = int(getattr(args, "lstm_sequence", 100))
    repeats = int(getattr(args, "lstm_repeats", 3))
    rows = _train_step_row(batch, sequence, repeats, device, minimax=False)
    if getattr(args, "lstm_minimax", False):
        rows += _train_step_row(batch, sequence, repeats, device, minimax=True)
    return rows + _memory_rows()


def format_rows(rows: list[dict[str, Any]]) -> str:
    lines = []
    for row in rows:
        ratio = "" if row["ratio"] is None else f"{row['ratio']:.3g}"
        lines.append(
            f"{row['name']}: {row['value']:.4g} {row['unit']} (baseline {row['baseline']:.4g}, "
            f"ratio {ratio}; goal {row['goal']})\n    {row['note']}"
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    print(format_rows(measure(args)))
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run(parser.parse_args())


if __name__ == "__main__":
    raise SystemExit(main())
