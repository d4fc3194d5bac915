"""Where a training run keeps its files, and how to read them back.

A run lives in ``<runs_root>/<experiment>/<algo>/<scenario>/seed_<N>/`` (``<experiment>``
is ``<experiment>.<variant>`` for a run of one of an experiment's variants), where
``<scenario>`` is the run's label: the scenario's name, plus a short digest of the game
rules that differ from the shipped scenario of that name (``benchmark.experiments.game``)::

    config.json              the resolved run config (what `bench train` was asked to do,
                             every game rule included, under "game")
    checkpoints/step_K.zip   SB3 model every `checkpoint_every` steps (K zero-padded, 7 digits)
    checkpoints/step_K.json  {"timesteps": K, "episodes": E} when that checkpoint was taken
    episodes.csv             one row per finished training episode (``EPISODE_COLUMNS``)
    tb/                      TensorBoard events
    train_done.json          written last: the run finished training
    eval/step_K.json         evaluation of one checkpoint against each opponent
    eval_done.json           every checkpoint evaluated

Every file is written through a temporary file and renamed, so a kill at any moment
leaves either the old file or the new one, never half of one. A run without
``train_done.json`` is unfinished and is trained again from the start.
"""

from __future__ import annotations

import json
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
from gymnasium.vector import AutoresetMode

import algos
import envs  # noqa: F401  (registers the ids)
from algos.lstm_dqn import LSTMDQN
from benchmark.experiments.configs import RunConfig, validate_model
from benchmark.experiments.game import game_from_config
from envs.experts import Opponent
from envs.files import write_atomic
from envs.layout import REWARD_TERMS
from envs.scenario import Randomization
from envs.vector_env import DogfightGoalVectorEnv, DogfightVectorEnv

EPISODE_COLUMNS: tuple[str, ...] = (
    "episode",
    "timesteps",
    "return",
    "normalised_return",
    "length",
    "outcome",
    "end_reason",
    *REWARD_TERMS,
    "hits_red",
    "hits_blue",
    "final_health_red",
    "final_health_blue",
)
_STEP_NAME = re.compile(r"^step_(\d{7,})$")


def step_name(timesteps: int) -> str:
    """``step_0001000`` for 1000 steps: names sort in step order."""
    return f"step_{int(timesteps):07d}"


def write_json_atomic(path: Path | str, obj: Any) -> Path:
    """``obj`` as indented JSON at ``path``, atomically."""
    return write_atomic(path, json.dumps(obj, indent=2, sort_keys=False) + "\n")


def read_json(path: Path | str) -> Any:
    """The JSON document at ``path``."""
    return json.loads(Path(path).read_text(encoding="utf-8"))


@dataclass(frozen=True)
class RunPaths:
    """The files of one run directory."""

    root: Path

    @classmethod
    def of(cls, runs_root: Path | str, experiment: str, algo: str, scenario: str,
           seed: int) -> RunPaths:
        return cls(Path(runs_root) / experiment / algo / scenario / f"seed_{int(seed)}")

    @classmethod
    def of_config(cls, runs_root: Path | str, config: RunConfig) -> RunPaths:
        """The directory of a resolved run config: its ``scenario`` is the run's label
        (the scenario's name, plus a digest where a game rule differs; :mod:`.game`)."""
        return cls.of(runs_root, config.group, config.algo, config.scenario, config.seed)

    @property
    def config(self) -> Path:
        return self.root / "config.json"

    @property
    def checkpoints_dir(self) -> Path:
        return self.root / "checkpoints"

    @property
    def episodes_csv(self) -> Path:
        return self.root / "episodes.csv"

    @property
    def tb_dir(self) -> Path:
        return self.root / "tb"

    @property
    def train_done(self) -> Path:
        return self.root / "train_done.json"

    @property
    def eval_dir(self) -> Path:
        return self.root / "eval"

    @property
    def eval_done(self) -> Path:
        return self.root / "eval_done.json"

    @property
    def finished(self) -> bool:
        """Trained and evaluated: what a report reads and a plan skips."""
        return self.train_done.is_file() and self.eval_done.is_file()

    def checkpoint(self, timesteps: int) -> Path:
        return self.checkpoints_dir / f"{step_name(timesteps)}.zip"

    def checkpoint_meta(self, timesteps: int) -> Path:
        return self.checkpoints_dir / f"{step_name(timesteps)}.json"

    def evaluation(self, timesteps: int) -> Path:
        return self.eval_dir / f"{step_name(timesteps)}.json"

    def checkpoints(self) -> list[tuple[int, Path]]:
        """``(timesteps, zip path)`` of every stored checkpoint, in step order."""
        found = []
        for path in self.checkpoints_dir.glob("step_*.zip"):
            match = _STEP_NAME.match(path.stem)
            if match:
                found.append((int(match.group(1)), path))
        return sorted(found)

    def evaluations(self) -> list[dict[str, Any]]:
        """Every stored checkpoint evaluation, in step order."""
        return [read_json(path) for path in sorted(self.eval_dir.glob("step_*.json"))]

    def load_config(self) -> RunConfig:
        """The run's stored config (a malformed one raises ``ConfigError`` naming it)."""
        return validate_model(RunConfig, read_json(self.config), self.config)


def checkpoint_timesteps(path: Path | str) -> int:
    """The step count in a checkpoint file name (``step_0001000.zip`` -> 1000)."""
    match = _STEP_NAME.match(Path(path).stem)
    if not match:
        raise ValueError(f"{path}: not a checkpoint name (expected step_<7+ digits>.zip)")
    return int(match.group(1))


def run_of_checkpoint(path: Path | str) -> RunPaths:
    """The run a checkpoint file belongs to (``<run>/checkpoints/step_K.zip``)."""
    return RunPaths(Path(path).resolve().parent.parent)


ACTING_NETWORKS: tuple[str, ...] = ("online", "target")
"""Which of a checkpoint's Q-networks acts: ``online`` (the one trained, as SB3 predicts)
or ``target`` (SB3's Polyak average of it, ``tau`` per env step)."""


def load_model(run: RunPaths | Path | str, checkpoint: Path | str, device: str = "cpu",
               network: str | None = None) -> Any:
    """The SB3 model stored in ``checkpoint`` of ``run``, ready for ``predict``; with
    ``network="target"`` it acts with its target network's weights (see `ACTING_NETWORKS`).
    None: the network the run's evaluation acts with (``evaluation.network``), so a
    checkpoint plays everywhere as its evaluation scored it."""

    paths = run if isinstance(run, RunPaths) else RunPaths(Path(run))
    config = paths.load_config()
    network = network or config.evaluation.acting_network
    if network not in ACTING_NETWORKS:
        raise ValueError(f"network {network!r}; allowed: {', '.join(ACTING_NETWORKS)}")
    cls = algos.ALGOS[config.algo].algorithm_class(config.minimax)
    with warnings.catch_warnings():
        # A model trained with n-step returns stores SB3's n-step buffer class, and SB3 warns on
        # loading it that n_steps "is ignored": it is not, the class is the n-step one.
        warnings.filterwarnings("ignore", message=r"`n_steps=\d+` is ignored")
        model = cls.load(str(checkpoint), device=device)
    if network == "target":
        model.policy.q_net.load_state_dict(model.policy.q_net_target.state_dict())
    return model


def game_arguments(config: RunConfig, fixed_posture: bool = False) -> dict[str, Any]:
    """``scenario`` and ``aircraft`` env arguments of the game the run was trained in (its
    stored rules; a config stored before they were is read by its scenario name).

    ``fixed_posture`` turns the scenario's ``randomize`` section off: a run trained from
    randomized postures is still evaluated from the experiment's own posture.
    """
    if config.game is None:
        return {"scenario": config.scenario}

    game = game_from_config(config.game)
    scenario = game.scenario
    if fixed_posture and scenario.randomize.enabled:
        scenario = scenario.model_copy(update={"randomize": Randomization()})
    return {"scenario": scenario, "aircraft": game.aircraft}


def make_env(config: RunConfig, opponent: str | Opponent | None = None, **kwargs: Any) -> Any:
    """One gymnasium env as the run trained on (``opponent``, a name or an opponent object,
    replaces the training one)."""


    return gym.make(config.env_id, **game_arguments(config),
                    opponent=opponent or config.opponent, **kwargs)


def make_vector_env(config: RunConfig, num_envs: int, opponent: str | None = None,
                    fixed_posture: bool = False, autoreset: bool = True) -> Any:
    """``num_envs`` rounds of the run's env stepped together (the native vector env);
    ``fixed_posture`` as :func:`game_arguments`; ``autoreset=False``: each round is played
    once (Gymnasium's ``DISABLED`` autoreset mode)."""

    cls = DogfightGoalVectorEnv if config.env_id == "TZSG3D-Goal-v0" else DogfightVectorEnv
    mode = AutoresetMode.NEXT_STEP if autoreset else AutoresetMode.DISABLED
    return cls(num_envs=num_envs, **game_arguments(config, fixed_posture),
               opponent=opponent or config.opponent, autoreset_mode=mode)


def is_recurrent(model: Any) -> bool:
    """Whether ``model.predict`` takes and returns a hidden state (the LSTM algorithms)."""

    return isinstance(model, LSTMDQN)
