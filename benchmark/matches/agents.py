"""Agents a user can keep: one checkpoint of a run, exported on its own and loaded in one call.

A run directory holds every checkpoint, the episode log, TensorBoard events and the
evaluations; what a user wants to keep and share is one trained policy. An *agent
directory* is that policy and just enough to play it again::

    model.zip     the checkpoint (``<run>/checkpoints/step_K.zip``, copied)
    config.json   the run's config: algo, minimax, env_id and every game rule ("game")
    agent.json    what it is: algo, experiment, scenario label, seed, timesteps, the
                  Q-network it acts with (its run's ``evaluation.network``), the
                  checkpoint's stored evaluation (``<run>/eval/step_K.json``) if any

``load_agent(path)`` gives an :class:`Agent`: ``predict`` as the SB3 model, and
``as_opponent(n)`` for the game's opponent protocol (``envs.experts.Opponent``), which plays
the agent greedily for either side of a ``DogfightCore`` (``bench play --red agent:PATH``).
"""

from __future__ import annotations

import shutil
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from benchmark.experiments.configs import RunConfig, validate_model
from benchmark.experiments.game import Game, game_from_config, resolve_game
from benchmark.experiments.runs import (
    RunPaths,
    is_recurrent,
    load_model,
    read_json,
    write_json_atomic,
)
from envs.aircraft import AircraftLimits, load_aircraft
from envs.experts import Opponent
from envs.files import write_file_atomic
from envs.goal_env import GoalReward
from envs.info import posture
from envs.layout import BLUE, RED
from envs.scenario import Scenario, aircraft_source

MODEL_FILE = "model.zip"
CONFIG_FILE = "config.json"
AGENT_FILE = "agent.json"
AGENT_FILES: tuple[str, ...] = (MODEL_FILE, CONFIG_FILE, AGENT_FILE)
FORMAT = 1
"""``agent.json``'s ``format``: raised when a change would make old agents load wrongly."""
GOAL_ENV_ID = "TZSG3D-Goal-v0"


class AgentError(ValueError):
    """A path that holds no loadable agent; one line naming the path and what is wrong."""


# ---------------------------------------------------------------------------- export
def export_agent(run: RunPaths, timesteps: int, out_dir: Path | str) -> Path:
    """Write the agent of ``run``'s checkpoint at ``timesteps`` steps into ``out_dir``.

    Each file is written atomically and ``agent.json`` last (an older one is removed
    first), so an interrupted export never looks like a complete agent. Returns
    ``out_dir``.
    """
    checkpoint = run.checkpoint(timesteps)
    if not checkpoint.is_file():
        stored = ", ".join(str(step) for step, _ in run.checkpoints()) or "none"
        raise AgentError(f"{run.root}: no checkpoint at {timesteps} steps (stored: {stored})")
    config = run.load_config()  # validated: a malformed config is not exported
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / AGENT_FILE).unlink(missing_ok=True)  # re-exporting: never an old agent.json
    write_file_atomic(out / MODEL_FILE, lambda tmp: shutil.copyfile(checkpoint, tmp))
    write_json_atomic(out / CONFIG_FILE, read_json(run.config))
    meta = run.checkpoint_meta(timesteps)
    evaluation = run.evaluation(timesteps)
    write_json_atomic(out / AGENT_FILE, {
        "format": FORMAT,
        "algo": config.algo,
        "minimax": config.minimax,
        "env_id": config.env_id,
        "experiment": config.group,
        "scenario": config.scenario,
        "seed": config.seed,
        "timesteps": int(timesteps),
        "network": config.evaluation.acting_network,  # the Q-network it acts with
        "episodes": read_json(meta).get("episodes") if meta.is_file() else None,
        "source": {"run": "/".join(run.root.resolve().parts[-4:]),
                   "checkpoint": str(checkpoint.relative_to(run.root))},
        "evaluation": read_json(evaluation) if evaluation.is_file() else None,
    })
    return out


# ---------------------------------------------------------------------------- load
def agent_directory(path: Path | str) -> Path:
    """The agent directory ``path`` names (the directory itself, or its ``model.zip``)."""
    given = Path(path)
    if str(path) == "":
        raise AgentError("no agent path given (expected agent:PATH, PATH an agent directory)")
    if not given.exists():
        raise AgentError(f"{given}: no such file or directory")
    directory = given.parent if given.is_file() and given.name == MODEL_FILE else given
    if not directory.is_dir():
        raise AgentError(f"{given}: not an agent directory nor its {MODEL_FILE}")
    missing = [name for name in AGENT_FILES if not (directory / name).is_file()]
    if missing:
        raise AgentError(f"{directory}: not an agent directory (missing {', '.join(missing)}; "
                         "export one with benchmark.matches.agents.export_agent)")
    return directory


def load_agent(path: Path | str) -> Agent:
    """The agent in directory ``path`` (or ``path`` = its ``model.zip``), model on the CPU."""
    directory = agent_directory(path)
    try:
        config = validate_model(RunConfig, read_json(directory / CONFIG_FILE),
                                directory / CONFIG_FILE)
        info = read_json(directory / AGENT_FILE)
        game = trained_game(config)
    except ValueError as error:  # ConfigError, GameError, JSONDecodeError: one line each
        raise AgentError(f"{directory}: {_one_line(error)}") from None
    if not isinstance(info, dict) or info.get("format") != FORMAT:
        raise AgentError(f"{directory / AGENT_FILE}: not an agent file of format {FORMAT}")
    try:
        # an agent directory holds a run's config.json at its root, as a run does
        model = load_model(RunPaths(directory), directory / MODEL_FILE, device="cpu")
    except Exception as error:  # SB3 raises many kinds for a damaged zip; name the file
        raise AgentError(f"{directory / MODEL_FILE}: cannot load the {config.algo} model "
                         f"({type(error).__name__}: {_one_line(error)})") from None
    return Agent(directory, config, model, info, game)


def trained_game(config: RunConfig) -> Game:
    """The game the run was trained in (its stored rules; an old config by scenario name)."""
    if config.game is not None:
        return game_from_config(config.game)
    return resolve_game(config.scenario)


def _one_line(error: BaseException) -> str:
    return "; ".join(line.strip() for line in str(error).splitlines() if line.strip())


# ---------------------------------------------------------------------------- the agent
@dataclass
class Agent:
    """A loaded agent: its run config, SB3 model, ``agent.json`` and the game it learned."""

    path: Path
    config: RunConfig
    model: Any
    info: dict[str, Any]
    game: Game
    goal: GoalReward | None = field(init=False, repr=False)
    """The goal arithmetic of the trained game, for goal-conditioned agents (else None)."""

    def __post_init__(self) -> None:
        self.goal = (GoalReward.for_scenario(self.game.scenario, None)
                     if self.goal_conditioned else None)

    @property
    def algo(self) -> str:
        return self.config.algo

    @property
    def recurrent(self) -> bool:
        """Whether :meth:`predict` takes and returns a hidden state (LSTM algorithms)."""
        return is_recurrent(self.model)

    @property
    def goal_conditioned(self) -> bool:
        """Whether the model reads ``{observation, achieved_goal, desired_goal}`` (HER)."""
        return self.config.env_id == GOAL_ENV_ID

    @property
    def name(self) -> str:
        """How a match table names it."""
        return f"agent:{self.path} ({self.algo})"

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """The model's ``predict``, greedy by default: ``(actions, state)``.

        Recurrent models take and return their hidden state (zeroed where
        ``episode_start`` is True); the others ignore both and return ``None`` as state.
        """
        if self.recurrent:
            return self.model.predict(observation, state=state, episode_start=episode_start,
                                      deterministic=deterministic)
        actions, _ = self.model.predict(observation, deterministic=deterministic)
        return actions, None

    def wrap_observation(self, observation: np.ndarray, info: Mapping[str, Any]) -> Any:
        """The model's input from a side's 14-dim view and that side's ``info``.

        The view itself, or for a goal-conditioned agent the dict ``TZSG3D-Goal-v0``
        builds: the achieved goal from the info's ``range_m``, ``ata_deg``, ``aa_deg``
        (every API reports them from the side's own point of view) and the desired goal of
        the game the agent was trained in. Works for one round or a batch.
        """
        if not self.goal_conditioned:
            return observation
        return self.goal_observation(np.asarray(observation), info["range_m"],
                                     info["ata_deg"], info["aa_deg"])

    def goal_observation(self, observation: np.ndarray, range_m: Any, ata_deg: Any,
                         aa_deg: Any) -> dict[str, np.ndarray]:
        """``{observation, achieved_goal, desired_goal}`` as the goal envs build it, from a
        side's view and its posture on the opponent (range m, own ATA and AA, degrees)."""
        if self.goal is None:
            raise ValueError(f"agent {self.path} ({self.config.env_id}) takes no goal")
        achieved = self.goal.achieved_goal(range_m, ata_deg, aa_deg)
        desired = np.broadcast_to(self.goal.desired_goal, achieved.shape).copy()
        return {"observation": observation, "achieved_goal": achieved, "desired_goal": desired}

    def check_game(self, scenario: Scenario, aircraft: AircraftLimits | None = None) -> None:
        """Raise ``ValueError`` where ``scenario`` shows the agent another view than it
        learned from: the observation section (kind and scales) and the hard deck that
        heights are measured from. ``aircraft``: the limits flown, by default the
        scenario's own (as ``DogfightCore`` takes them)."""
        trained = self.game.scenario.observation
        given = scenario.observation
        if given.kind != trained.kind:
            raise ValueError(
                f"agent {self.path} was trained on the {trained.kind!r} observation, scenario "
                f"{scenario.name!r} gives the {given.kind!r} one (scenario.observation.kind)")
        differ = [f"observation.{key} {getattr(trained, key)!r} -> {getattr(given, key)!r}"
                  for key in type(trained).model_fields
                  if getattr(trained, key) != getattr(given, key)]
        limits = aircraft if aircraft is not None else load_aircraft(
            aircraft_source(scenario.aircraft))
        if limits.hard_deck_m != self.game.aircraft.hard_deck_m:
            differ.append(f"aircraft.hard_deck_m {self.game.aircraft.hard_deck_m!r} -> "
                          f"{limits.hard_deck_m!r}")
        if differ:
            raise ValueError(f"agent {self.path} would see another observation in scenario "
                             f"{scenario.name!r} than it was trained on: {'; '.join(differ)}")

    def as_opponent(self, n_rounds: int = 1) -> Opponent:
        """The agent as an ``envs.experts.Opponent`` over ``n_rounds`` rounds, either side."""
        return AgentOpponent(self, n_rounds)


class AgentOpponent:
    """An :class:`Agent` played greedily in every round of a core, for red or for blue.

    It reads ``core.observation(side)`` (each side's own view), so one policy plays either
    side; a recurrent agent keeps one hidden state per round, zeroed by ``reset``. The
    game is checked against the agent's on the first ``act`` with each core.
    """

    def __init__(self, agent: Agent, n_rounds: int = 1) -> None:
        if isinstance(n_rounds, bool) or int(n_rounds) != n_rounds or n_rounds < 1:
            raise ValueError(f"n_rounds must be a positive integer, got {n_rounds!r}")
        self.agent = agent
        self.n_rounds = int(n_rounds)
        self.name = agent.name
        self._state: Any = None
        self._episode_start = np.ones(self.n_rounds, dtype=bool)
        self._checked: Any = None  # the core whose game was last checked

    def reset(self, mask: np.ndarray | None = None,
              seeds: int | Sequence[int] | None = None) -> None:
        """Zero the hidden state of the chosen rounds (all without ``mask``). Greedy play
        draws no random numbers, so ``seeds`` changes nothing."""
        if mask is None:
            self._episode_start[:] = True
            return
        chosen = np.asarray(mask, dtype=bool)
        if chosen.shape != (self.n_rounds,):
            raise ValueError(f"reset mask has shape {chosen.shape}; expected ({self.n_rounds},)")
        self._episode_start |= chosen

    def act(self, core: Any, side: int) -> np.ndarray:
        """The agent's greedy action in every round of ``core`` as ``side`` (done rounds
        included; the core ignores them)."""
        if side not in (RED, BLUE):
            raise ValueError(f"side must be 0 (red) or 1 (blue), got {side!r}")
        if core is not self._checked:
            if core.n_rounds != self.n_rounds:
                raise ValueError(f"{self.name} was built for {self.n_rounds} rounds, the core "
                                 f"has {core.n_rounds}")
            self.agent.check_game(core.scenario, core.limits)
            self._checked = core
        observation: Any = core.observation(side)
        if self.agent.goal_conditioned:
            observation = self.agent.goal_observation(observation, *posture(core, side))
        actions, self._state = self.agent.predict(observation, self._state,
                                                  self._episode_start.copy())
        self._episode_start[:] = False
        return np.asarray(actions, dtype=np.int64).reshape(self.n_rounds)

