"""Training one run of one algorithm from one posture, with its checkpoints and logs.

A run trains ``timesteps`` decisions against the experiment's training opponent and writes
into its run directory (layout in :mod:`benchmark.experiments.runs`): the resolved config
first, an SB3 checkpoint every ``checkpoint_every`` decisions, one row per finished
episode, TensorBoard events, and ``train_done.json`` last. Training is seeded from the
config alone, so on CPU the same config gives the same checkpoints; an unfinished run is
trained again from the start rather than resumed, which keeps that guarantee.
"""

from __future__ import annotations

import platform
import shutil
import time
from collections.abc import Callable
from datetime import UTC, datetime
from functools import partial
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
import pandas as pd
import torch as th
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import configure
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

import algos
from benchmark.experiments.configs import (
    ConfigError,
    Experiment,
    RunConfig,
    list_experiments,
    load_experiment,
)
from benchmark.experiments.game import game_rules, rule_differences
from benchmark.experiments.machine import cpu_model, cpu_vendor
from benchmark.experiments.retention import EvaluateAndPrune
from benchmark.experiments.runs import (
    EPISODE_COLUMNS,
    RunPaths,
    make_env,
    read_json,
    write_json_atomic,
)
from envs.core import DogfightCore
from envs.experts import make_opponent
from envs.files import write_file_atomic
from envs.info import REWARD_TERMS
from envs.reward import normalise_episode_return
from envs.scenario import apply_overrides

if TYPE_CHECKING:
    from benchmark.experiments.configs import Experiment

# progress(done_timesteps, total_timesteps); called every PROGRESS_EVERY decisions
Progress = Callable[[int, int], None]
# on_checkpoint(timesteps): called once a checkpoint is on disk (bench tune evaluates it)
CheckpointHook = Callable[[int], None]
PROGRESS_EVERY = 100


class StepTimer(gym.Wrapper):
    """Adds up the wall time spent inside the environment's ``step`` (the game itself)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.seconds = 0.0

    def step(self, action: Any) -> Any:
        start = time.perf_counter()
        result = self.env.step(action)
        self.seconds += time.perf_counter() - start
        return result


class PostureStages(gym.Wrapper):
    """Starts each training round under the scenario of the current stage of a posture
    curriculum; the game rules stay the run's own. The run's decisions are counted as this
    env's times ``n_envs`` (the envs of a vector env step together)."""

    def __init__(self, env: gym.Env, stages: list[tuple[int, dict[str, Any]]],
                 n_envs: int = 1) -> None:
        super().__init__(env)
        game = env.unwrapped
        self.base = game.scenario
        self.stages = [(int(start), apply_overrides(self.base, overrides))
                       for start, overrides in stages]
        self.n_envs = n_envs
        self.decisions = 0
        self.current: Any = None

    def scenario_at(self, decisions: int) -> Any:
        """The scenario rounds start from after ``decisions`` decisions."""
        chosen = self.base
        for start, scenario in self.stages:
            if decisions >= start:
                chosen = scenario
        return chosen

    def reset(self, **kwargs: Any) -> Any:
        wanted = self.scenario_at(self.decisions)
        if wanted is not self.current:
            game = self.env.unwrapped
            game.scenario = wanted
            game.core = DogfightCore(wanted, n_rounds=1, backend=game.core.backend,
                                     aircraft=game.core.limits)
            self.current = wanted
        return self.env.reset(**kwargs)

    def step(self, action: Any) -> Any:
        self.decisions += self.n_envs
        return self.env.step(action)


class OpponentCurriculum(BaseCallback):
    """Replaces the training envs' opponent at the steps of ``opponent_curriculum``."""

    def __init__(self, envs: list[gym.Env], stages: list[tuple[int, str]],
                 mixture_weights: dict[str, float] | None = None) -> None:
        super().__init__(verbose=0)
        self.games = [env.unwrapped for env in envs]
        self.stages = list(stages)
        self.mixture_weights = mixture_weights
        self.current: str | None = None

    def _on_training_start(self) -> None:
        self._on_step()

    def _on_step(self) -> bool:
        wanted = None
        for start, name in self.stages:
            if self.num_timesteps >= start:
                wanted = name
        if wanted is not None and wanted != self.current:
            for game in self.games:
                game.opponent = make_opponent(wanted, 1, seed=0,
                                              mixture_weights=self.mixture_weights)
            self.current = wanted
        return True


class EpisodeLog(BaseCallback):
    """Per-episode training log, checkpoints every ``checkpoint_every`` steps, progress.

    Works on the run's VecEnv, one env or ``n_envs``: ``infos`` carry every reward term,
    the hits and the outcome of each decision (``envs.info``), summed per env until that
    env's round ends. ``checkpoint_every`` is a multiple of ``n_envs`` (the config checks).
    """

    def __init__(self, paths: RunPaths, checkpoint_every: int, total: int,
                 return_bounds: tuple[float, float], progress: Progress | None = None,
                 on_checkpoint: CheckpointHook | None = None) -> None:
        super().__init__(verbose=0)
        self.paths = paths
        self.on_checkpoint = on_checkpoint
        self.checkpoint_every = checkpoint_every
        self.total = total
        self.return_bounds = return_bounds
        self.progress = progress
        self.rows: list[dict[str, Any]] = []
        self.save_seconds = 0.0
        self.gradient_seconds = 0.0
        self._rollout_ended: float | None = None
        self._sums: list[dict[str, float]] = []

    @staticmethod
    def _empty_sums() -> dict[str, float]:
        return {**dict.fromkeys(REWARD_TERMS, 0.0), "hits_red": 0.0, "hits_blue": 0.0,
                "length": 0.0}

    # SB3's off-policy loop alternates collect_rollouts (which opens with on_rollout_start
    # and closes with on_rollout_end) and train(): the time between the two is the
    # gradient updates.
    def _on_rollout_end(self) -> None:
        self._rollout_ended = time.perf_counter()

    def _on_rollout_start(self) -> None:
        if self._rollout_ended is not None:
            self.gradient_seconds += time.perf_counter() - self._rollout_ended
            self._rollout_ended = None

    def _on_training_start(self) -> None:
        self._sums = [self._empty_sums() for _ in range(self.training_env.num_envs)]

    def _on_training_end(self) -> None:
        self._on_rollout_start()

    def _on_step(self) -> bool:
        for env, (info, done) in enumerate(zip(self.locals["infos"], self.locals["dones"],
                                               strict=True)):
            sums = self._sums[env]
            for term in REWARD_TERMS:
                sums[term] += float(info[term])
            hits = info["hits"]
            sums["hits_red"] += float(hits[0])
            sums["hits_blue"] += float(hits[1])
            sums["length"] += 1
            if bool(done):
                self._end_episode(env, info)
        if self.num_timesteps % self.checkpoint_every == 0:
            self.save_checkpoint()
        if self.progress is not None and (
            self.num_timesteps % PROGRESS_EVERY == 0 or self.num_timesteps == self.total
        ):
            self.progress(self.num_timesteps, self.total)
        # SB3 ends a rollout only after train_freq steps of the vector env: with several
        # envs those can run past the total (a recurrent run's 1,600 decisions a rollout
        # took 300,000 to 300,800). Stop at the total, after its checkpoint.
        return self.num_timesteps < self.total

    def _end_episode(self, env: int, info: dict[str, Any]) -> None:
        sums = self._sums[env]
        episode_return = sums["r_env"] + sums["r_shape"]
        row = {
            "episode": len(self.rows) + 1,
            "timesteps": self.num_timesteps,
            "return": episode_return,
            "normalised_return": float(normalise_episode_return(episode_return,
                                                                self.return_bounds)),
            "length": int(sums["length"]),
            "outcome": str(info["outcome"]),
            "end_reason": str(info["end_reason"]),
            **{term: sums[term] for term in REWARD_TERMS},
            "hits_red": int(sums["hits_red"]),
            "hits_blue": int(sums["hits_blue"]),
            "final_health_red": int(info["health"][0]),
            "final_health_blue": int(info["health"][1]),
        }
        self.rows.append(row)
        for key in ("return", "normalised_return", "length"):
            self.logger.record(f"episode/{key}", row[key])
        self.logger.record("episode/win", float(row["outcome"] == "win"))
        self.logger.dump(self.num_timesteps)
        self._sums[env] = self._empty_sums()

    def save_checkpoint(self) -> None:
        start = time.perf_counter()
        steps = self.num_timesteps
        write_file_atomic(self.paths.checkpoint(steps), lambda tmp: self.model.save(tmp))
        write_json_atomic(self.paths.checkpoint_meta(steps),
                          {"timesteps": steps, "episodes": len(self.rows)})
        self.write_episodes()
        self.save_seconds += time.perf_counter() - start
        if self.on_checkpoint is not None:
            self.on_checkpoint(steps)

    def write_episodes(self) -> None:
        frame = pd.DataFrame(self.rows, columns=list(EPISODE_COLUMNS))
        write_file_atomic(self.paths.episodes_csv, lambda tmp: frame.to_csv(tmp, index=False))


def train_run(config: RunConfig, paths: RunPaths, progress: Progress | None = None,
              on_checkpoint: CheckpointHook | None = None) -> dict[str, Any]:
    """Train the run ``config`` into ``paths`` (skipped when already finished).

    ``on_checkpoint(timesteps)`` runs after each checkpoint is written; an exception it
    raises stops training there and leaves the run unfinished (no ``train_done.json``).

    Returns the content of ``train_done.json``: wall time and its split into gradient
    updates, environment steps, checkpoint writes and the rest (acting, replay buffer,
    SB3's loop). With ``keep_checkpoints: best_and_last`` each checkpoint is evaluated
    as it is written (:mod:`.retention`); that time is ``eval_s``, outside ``wall_s``.
    """


    if paths.train_done.is_file():
        return read_json(paths.train_done)
    if paths.root.exists():
        shutil.rmtree(paths.root)  # unfinished: its checkpoints came from a run cut short
    paths.root.mkdir(parents=True)
    write_json_atomic(paths.config, config.as_json())

    start = time.perf_counter()
    pruner = None
    if config.keep_checkpoints == "best_and_last":
        pruner = on_checkpoint = EvaluateAndPrune(paths, on_checkpoint)
    timers = [StepTimer(_training_env(config)) for _ in range(config.envs)]
    # What SB3 makes of one gym env (Monitor, then DummyVecEnv), for any number of envs.
    env = DummyVecEnv([partial(Monitor, timer) for timer in timers])
    scenario = timers[0].unwrapped.scenario
    model = algos.build(config.algo, env, minimax=config.minimax, seed=config.seed,
                        **config.build_arguments())
    model.set_logger(configure(str(paths.tb_dir), ["tensorboard"]))
    log = EpisodeLog(paths, config.checkpoint_every, config.timesteps,
                     tuple(scenario.reward.episode_return_bounds), progress, on_checkpoint)
    try:
        callbacks: list[BaseCallback] = [log]
        if config.opponent_curriculum:
            callbacks.insert(0, OpponentCurriculum(timers, config.opponent_curriculum,
                                                   config.mixture_weights))
        model.learn(total_timesteps=config.timesteps, callback=CallbackList(callbacks),
                    log_interval=None)
        if model.num_timesteps % config.checkpoint_every:
            log.save_checkpoint()  # the last, partial interval
    finally:
        log.write_episodes()
        env.close()
    env_seconds = sum(timer.seconds for timer in timers)
    evaluating = pruner.seconds if pruner is not None else 0.0
    wall = time.perf_counter() - start - evaluating
    done = {
        "wall_s": wall,
        "gradient_s": log.gradient_seconds,
        "env_s": env_seconds,
        "checkpoint_s": log.save_seconds,
        "other_s": wall - log.gradient_seconds - env_seconds - log.save_seconds,
        "eval_s": evaluating,
        "timesteps": int(model.num_timesteps),
        "episodes": len(log.rows),
        "n_envs": config.envs,
        "device": str(model.device),
        # recurrent runs of one seed differ between CPU vendors (reports/reference/)
        "cpu": cpu_model(),
        "cpu_vendor": cpu_vendor(),
        "torch_threads": th.get_num_threads(),
        "python": platform.python_version(),
        "finished_utc": datetime.now(UTC).isoformat(timespec="seconds"),
    }
    write_json_atomic(paths.train_done, done)
    return done


def _training_env(config: RunConfig) -> gym.Env:
    """One of the run's training envs, with its posture curriculum if it has one."""
    env = make_env(config, opponent=make_opponent(config.opponent, 1, seed=0,
                                                  mixture_weights=config.mixture_weights))
    if config.posture_curriculum:
        env = PostureStages(env, config.posture_curriculum, config.envs)
    return env


def summarise_episodes(paths: RunPaths, last: int = 20) -> str:
    """``N episodes, last-20 win rate W%, normalised return R`` for one-line summaries."""
    if not paths.episodes_csv.is_file():
        return "no episodes"
    frame = pd.read_csv(paths.episodes_csv)
    if frame.empty:
        return "0 episodes"
    tail = frame.tail(last)
    wins = float(np.mean(tail["outcome"] == "win"))
    return (f"{len(frame)} episodes, last {len(tail)}: win {wins:.0%}, "
            f"normalised return {tail['normalised_return'].mean():.3f}")


# -- CLI -------------------------------------------------------------------------------------
def default_experiment(scenario: str) -> str:
    """The first experiment (by name) that lists ``scenario``: fig10 for 9a/9b, fig11 for 9c.

    Experiments with variants (ablations.yaml) are never a default. Any other scenario (a
    path to a user's file) trains under fig11's settings.
    """

    for name in list_experiments():
        experiment = load_experiment(name)
        if (isinstance(experiment, Experiment) and not experiment.variants
                and scenario in experiment.scenarios):
            return name
    return "fig11"


def training_experiment(name: str | None, scenario: str) -> Experiment:
    """The experiment ``name`` (default: :func:`default_experiment` of ``scenario``), refused
    when it trains no runs of its own (Fig. 12 draws on Fig. 10's)."""

    experiment = load_experiment(name or default_experiment(scenario))
    if not isinstance(experiment, Experiment):
        raise ConfigError(f"experiment {experiment.name!r} trains no runs of its own; "
                          f"use {experiment.uses.experiment!r}")
    return experiment


_DECIDE_NO_NUMBER: tuple[str, ...] = ("keep_checkpoints",)


def differing_keys(first: RunConfig | dict[str, Any],
                   second: RunConfig | dict[str, Any]) -> list[str]:
    """The keys whose values differ between two run configs (or exist in one; a config is
    a :class:`RunConfig` or a stored ``config.json``): top-level keys, and within ``game``
    the dotted game rules (``game.scenario.weapon_zone.active``); fields of the game that
    decide no number (names, notes) are not compared."""
    first = first.as_json() if isinstance(first, RunConfig) else first
    second = second.as_json() if isinstance(second, RunConfig) else second

    keys = sorted(k for k in set(first) | set(second)
                  if k not in ("game", *_DECIDE_NO_NUMBER) and first.get(k) != second.get(k))
    if "game" in first and "game" in second:
        keys += [f"game.{key}" for key in rule_differences(game_rules(first["game"]),
                                                           game_rules(second["game"]))]
    elif "game" in first or "game" in second:
        keys.append("game (one of the configs was stored without its game rules)")
    return keys


def check_stored_config(config: RunConfig, paths: RunPaths) -> None:
    """Refuse to mix a finished run trained under another config with this one."""
    if paths.train_done.is_file() and paths.config.is_file():
        changed = differing_keys(read_json(paths.config), config)
        if changed:
            raise ConfigError(
                f"{paths.config}: this finished run was trained with a different config "
                f"(differs in: {', '.join(changed)}); use another "
                f"--runs folder or delete {paths.root}")


