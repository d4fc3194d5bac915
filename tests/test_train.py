"""``bench train``: the run directory, the episode log, determinism and restarts."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from benchmark.experiments.configs import (
    Experiment,
    load_experiment,
    load_hyperparams,
    load_profile,
    parse_overrides,
    resolve_run,
)
from benchmark.experiments.machine import cpu_model, cpu_vendor
from benchmark.experiments.runs import EPISODE_COLUMNS, RunPaths, read_json
from benchmark.experiments.training import train_run
from envs.info import REWARD_TERMS

TINY = ["timesteps=1200", "checkpoint_every=400", "learning_starts=300", "batch_size=16",
        "policy_kwargs.net_arch=[16]", "evaluation.rounds=4"]


def _config(algo: str = "dqn", extra: list[str] | None = None) -> dict[str, Any]:
    experiment = load_experiment("fig11")
    assert isinstance(experiment, Experiment)
    overrides = TINY if algo == "dqn" else [t for t in TINY if "net_arch" not in t] + [
        "lstm_hidden_size=16", "fc_before=[16]", "fc_after=[16]", "sequence_length=10",
        "train_freq=50"]
    return resolve_run(experiment, algo, "fig9c", 0, "smoke", load_profile("smoke"),
                       load_hyperparams(), parse_overrides([*overrides, *(extra or [])]),
                       reading="paper")


@pytest.fixture(scope="module")
def dqn_run(tmp_path_factory: pytest.TempPathFactory) -> RunPaths:
    paths = RunPaths(tmp_path_factory.mktemp("train") / "run")
    train_run(_config(), paths)
    return paths


def test_run_directory(dqn_run: RunPaths) -> None:
    assert dqn_run.load_config() == _config()
    assert [step for step, _ in dqn_run.checkpoints()] == [400, 800, 1200]
    done = read_json(dqn_run.train_done)
    assert done["timesteps"] == 1200 and done["episodes"] > 0
    assert done["cpu_vendor"] == cpu_vendor() and done["cpu"] == cpu_model()
    parts = done["gradient_s"] + done["env_s"] + done["checkpoint_s"] + done["other_s"]
    assert parts == pytest.approx(done["wall_s"]) and done["gradient_s"] > 0
    assert any(dqn_run.tb_dir.glob("events.out.tfevents.*"))
    with zipfile.ZipFile(dqn_run.checkpoint(1200)) as archive:
        assert "policy.pth" in archive.namelist()


def test_episode_log(dqn_run: RunPaths) -> None:
    frame = pd.read_csv(dqn_run.episodes_csv)
    assert tuple(frame.columns) == EPISODE_COLUMNS
    assert frame["episode"].tolist() == list(range(1, len(frame) + 1))
    assert frame["timesteps"].is_monotonic_increasing and frame["timesteps"].max() <= 1200
    # episode lengths add up to the decision count at each episode's end
    assert (frame["length"].cumsum() == frame["timesteps"]).all()
    np.testing.assert_allclose(frame["return"], frame["r_env"] + frame["r_shape"])
    np.testing.assert_allclose(frame["normalised_return"], (frame["return"] + 1000) / 2000)
    assert set(frame["outcome"]) <= {"win", "loss", "draw"}
    assert set(REWARD_TERMS) <= set(frame.columns)
    # a loss by a kill leaves red with no health, a win leaves blue with none
    kills = frame[frame["end_reason"] == "kill"]
    assert (kills.loc[kills["outcome"] == "loss", "final_health_red"] == 0).all()
    assert (kills.loc[kills["outcome"] == "win", "final_health_blue"] == 0).all()
    for step, _ in dqn_run.checkpoints():
        meta = read_json(dqn_run.checkpoint_meta(step))
        assert meta["episodes"] == int((frame["timesteps"] <= step).sum())


@pytest.mark.parametrize("algo", ["dqn", "lstm_dqn"])
def test_same_config_same_run(algo: str, tmp_path: Path, dqn_run: RunPaths) -> None:
    import torch as th

    if algo == "dqn":
        first = dqn_run
    else:
        first = RunPaths(tmp_path / "a")
        train_run(_config(algo), first)
    second = RunPaths(tmp_path / "b")
    train_run(_config(algo), second)
    pd.testing.assert_frame_equal(pd.read_csv(first.episodes_csv),
                                  pd.read_csv(second.episodes_csv))

    def weights(paths: RunPaths) -> dict[str, th.Tensor]:
        with zipfile.ZipFile(paths.checkpoints()[-1][1]) as archive, \
                archive.open("policy.pth") as handle:
            return th.load(handle, map_location="cpu")

    a, b = weights(first), weights(second)
    assert a.keys() == b.keys() and all(th.equal(a[k], b[k]) for k in a)


def test_unfinished_run_starts_over(tmp_path: Path) -> None:
    paths = RunPaths(tmp_path / "run")
    paths.checkpoints_dir.mkdir(parents=True)
    stale = paths.checkpoint(9000)
    stale.write_bytes(b"left by a run that was killed")
    train_run(_config(extra=["timesteps=400"]), paths)
    assert not stale.exists() and [s for s, _ in paths.checkpoints()] == [400]
    before = paths.train_done.stat().st_mtime_ns
    train_run(_config(extra=["timesteps=400"]), paths)  # finished: nothing is redone
    assert paths.train_done.stat().st_mtime_ns == before


@pytest.mark.slow
def test_cli_rejects_bad_input(tmp_path: Path) -> None:
    def bench(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "benchmark.cli", "train", *args,
                               "--runs", str(tmp_path)], capture_output=True, text=True)

    bad = bench("dqn", "--set", "learning_rat=0.1")
    assert bad.returncode == 2 and "learning_rat" in bad.stdout and "allowed" in bad.stdout
    bad = bench("dqn", "--profile", "huge")
    assert bad.returncode == 2
    assert "allowed: smoke, quick, medium, large, ablation, paper" in bad.stdout
    bad = bench("rainbow")
    assert bad.returncode == 2 and "invalid choice" in bad.stderr
    assert not any(tmp_path.iterdir())  # nothing was written


def test_rounds_played_at_once(tmp_path: Path, dqn_run: RunPaths) -> None:
    """``n_envs``: the run's decisions come from that many rounds stepped together; the
    log keeps one row per finished round, checkpoints fall where they did, and a seed
    still fixes every number. Left unset, the stored config has no such key."""
    import torch as th

    from benchmark.experiments.configs import ConfigError

    config = _config(extra=["n_envs=4"])
    assert config.as_json()["n_envs"] == 4 and "n_envs" not in _config().as_json()
    first, second = RunPaths(tmp_path / "a"), RunPaths(tmp_path / "b")
    train_run(config, first)
    train_run(config, second)
    done = read_json(first.train_done)
    assert done["timesteps"] == 1200 and done["n_envs"] == 4
    assert [step for step, _ in first.checkpoints()] == [400, 800, 1200]
    frame = pd.read_csv(first.episodes_csv)
    assert (frame["timesteps"] % 4 == 0).all() and frame["timesteps"].is_monotonic_increasing
    # four rounds at a time: the finished ones hold every decision but those of the four
    # rounds still going at the end
    assert 1200 - 4 * 300 < frame["length"].sum() <= 1200
    assert not frame.equals(pd.read_csv(dqn_run.episodes_csv))
    pd.testing.assert_frame_equal(frame, pd.read_csv(second.episodes_csv))

    def weights(paths: RunPaths) -> dict[str, th.Tensor]:
        with zipfile.ZipFile(paths.checkpoints()[-1][1]) as archive, \
                archive.open("policy.pth") as handle:
            return th.load(handle, map_location="cpu")

    a, b = weights(first), weights(second)
    assert all(th.equal(a[k], b[k]) for k in a)
    # a rollout of train_freq steps of the vector env (4 x 250 decisions) would run past
    # the total: training stops there, at the checkpoint of the total
    long_rollouts = RunPaths(tmp_path / "c")
    done = train_run(_config(extra=["n_envs=4", "train_freq=250"]), long_rollouts)
    assert done["timesteps"] == 1200
    assert [step for step, _ in long_rollouts.checkpoints()] == [400, 800, 1200]
    for bad, message in (("n_envs=3", "checkpoint_every: 400 is not a multiple of n_envs 3"),
                         ("n_envs=0", "n_envs: expected a positive integer")):
        with pytest.raises(ConfigError, match=message):
            _config(extra=[bad])


@pytest.mark.parametrize("algo", ["dqn", "lstm_dqn"])
def test_n_step_run_trains_and_loads_as_an_n_step_model(algo: str, tmp_path: Path) -> None:
    import warnings

    from benchmark.experiments.runs import load_model

    paths = RunPaths(tmp_path / "run")
    train_run(_config(algo, ["n_steps=3", "timesteps=800", "evaluation.rounds=2"]), paths)
    with warnings.catch_warnings():
        warnings.filterwarnings("error", message=r"`n_steps")  # SB3's wrong "ignored" warning
        model = load_model(paths, paths.checkpoint(800))
    assert model.n_steps == 3
    if algo == "dqn":  # SB3's n-step buffer; the recurrent buffer reads n_steps at training
        assert model.replay_buffer_kwargs["n_steps"] == 3


@pytest.mark.parametrize("algo", ["dqn", "lstm_dqn"])
def test_learning_rate_falls_to_its_final_value(algo: str, tmp_path: Path,
                                                dqn_run: RunPaths) -> None:
    """``learning_rate_final``: the optimiser's rate falls linearly from ``learning_rate``
    at the first decision to the final value at the last, in the run's checkpoints; left
    unset, the stored config has no such key and the rate stays constant."""
    from benchmark.experiments.configs import ConfigError
    from benchmark.experiments.runs import load_model

    config = _config(algo, ["learning_rate_final=0.0"])
    assert config.as_json()["learning_rate_final"] == 0.0
    assert "learning_rate_final" not in _config(algo).as_json()
    start = float(config.hyperparams["learning_rate"])
    paths = RunPaths(tmp_path / "run")
    train_run(config, paths)
    model = load_model(paths, paths.checkpoint(1200))
    assert [model.lr_schedule(p) for p in (1.0, 0.5, 0.0)] == pytest.approx(
        [start, start / 2, 0.0])
    # the last gradient step falls within the last train_freq decisions of the run
    last_rate = model.policy.optimizer.param_groups[0]["lr"]
    train_freq = model.train_freq.frequency
    assert 0.0 <= last_rate <= start * train_freq / 1200 + 1e-12
    constant = load_model(dqn_run, dqn_run.checkpoint(1200))
    assert constant.policy.optimizer.param_groups[0]["lr"] == pytest.approx(
        float(_config().hyperparams["learning_rate"]))
    for bad, message in (("learning_rate_final=-0.1", "expected a number >= 0, got -0.1"),
                         ("learning_rate_final=fast", "expected a number >= 0, got 'fast'")):
        with pytest.raises(ConfigError, match=message):
            _config(algo, [bad])
