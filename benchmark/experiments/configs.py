"""The runner's configs under ``paper_configs/``: hyperparameters, experiments, profiles and
the paper's claims, validated on load.

Every problem (missing file, bad YAML, unknown key, wrong type, unknown algorithm, opponent
or scenario, a hyperparameter the algorithm does not take) raises :class:`ConfigError`,
whose message names the file, the field and what is allowed. :func:`resolve_run` turns an
experiment, an algorithm, a scenario, a seed, a profile and ``--set`` overrides into the
one flat run config that `bench train` stores as ``config.json``.
"""

from __future__ import annotations

import copy
import functools
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, Field, ValidationError, ValidationInfo, field_validator

import algos
from benchmark.experiments.game import GAME_PREFIXES, GameError, resolve_game
from envs.config_files import (
    ConfigFileError,
    StrictModel,
    config_dir,
    parse_yaml,
    resolve_config,
    validate,
)
from envs.config_files import read_yaml as _read_yaml
from envs.experts import EXPERT_NAMES
from envs.experts.opponent import member_weights
from envs.scenario import ScenarioError, apply_overrides, list_scenarios

ALGORITHM_ORDER: tuple[str, ...] = ("dqn", "ddqn", "dueling_dqn", "lstm_dqn", "lstm_dqn_her")
ENV_IDS: tuple[str, ...] = ("TZSG3D-v0", "TZSG3D-Goal-v0")
# Keys of a run config that `--set` may change besides the algorithm's hyperparameters.
RUN_KEYS: tuple[str, ...] = (
    "timesteps", "checkpoint_every", "minimax", "opponent", "opponent_curriculum",
    "posture_curriculum", "keep_checkpoints", "n_envs", "learning_rate_final",
    "mixture_weights", "exploration_max_decisions", "evaluation.opponents", "evaluation.rounds",
    "evaluation.seed", "evaluation.network",
)


class ConfigError(ConfigFileError):
    """A config failed to load or resolve; the message names file, field and allowed values."""




def _known(value: str, allowed: Sequence[str], what: str) -> str:
    if value not in allowed:
        raise ValueError(f"unknown {what} {value!r}; allowed: {', '.join(allowed)}")
    return value


class AlgorithmEntry(StrictModel):
    """One algorithm of ``hyperparams.yaml``: which env it learns on and its arguments."""

    env_id: Literal["TZSG3D-v0", "TZSG3D-Goal-v0"]
    minimax: bool
    hyperparams: dict[str, Any] = Field(default_factory=dict)


class HyperparamsFile(StrictModel):
    defaults: dict[str, Any] = Field(default_factory=dict)
    algorithms: dict[str, AlgorithmEntry]

    @field_validator("algorithms")
    @classmethod
    def _known_algorithms(cls, value: dict[str, AlgorithmEntry]) -> dict[str, AlgorithmEntry]:
        for name in value:
            _known(name, ALGORITHM_ORDER, "algorithm")
        return value

    def merged(self, algo: str) -> dict[str, Any]:
        """``defaults`` with the algorithm's own values on top."""
        return {**copy.deepcopy(self.defaults), **copy.deepcopy(self.algorithms[algo].hyperparams)}


class Evaluation(StrictModel):
    opponents: list[str]
    rounds: int = Field(gt=0)
    seed: int = Field(ge=0)
    network: Literal["online", "target"] | None = None
    """The Q-network a checkpoint acts with wherever it plays (evaluation, posture reports,
    kept agents): ``target`` is SB3's Polyak average of the online one; None: ``online``,
    as SB3 predicts and as every run stored before the key existed was evaluated."""

    @property
    def acting_network(self) -> str:
        """``network``, ``online`` when unset."""
        return self.network or "online"

    @field_validator("opponents")
    @classmethod
    def _known_opponents(cls, value: list[str]) -> list[str]:
        if not value:
            raise ValueError("at least one opponent is needed")
        for name in value:
            _known(name, EXPERT_NAMES, "opponent")
        return value


def _check_scenario(name: str) -> str:
    if name not in list_scenarios() and not Path(name).is_file():
        raise ValueError(f"unknown scenario {name!r}; allowed: {', '.join(list_scenarios())} "
                         f"or a path to a scenario file")
    return name


class Variant(StrictModel):
    """A named reading of an experiment: ``--set`` overrides (game rules, run keys,
    hyperparameters) applied to its runs, optionally to some of its algorithms only."""

    description: str = ""
    set: dict[str, Any] = Field(default_factory=dict)
    algorithms: list[str] | None = None
    """The algorithms this variant trains (None: the experiment's); any known algorithm,
    including ones the experiment's own list leaves out."""
    compared_with: list[str] | None = None
    """The variants the ablation report compares it with, the first with runs of the
    algorithm (None: the variant its name extends)."""

    @field_validator("algorithms")
    @classmethod
    def _known_algorithms(cls, value: list[str] | None) -> list[str] | None:
        for name in value or []:
            _known(name, ALGORITHM_ORDER, "algorithm")
        return value


class Finding(StrictModel):
    """One comparison an ablation round fixed before it ran, and what it reads as: the
    report recomputes ``variant`` minus ``against`` (Welch 95 % over seeds) from the stored
    runs and says whether the interval lies where ``expect`` says."""

    rounds: list[int] = Field(min_length=1)
    """The rounds that fixed this comparison (a later one may add seeds to it)."""
    algorithm: str
    variant: str
    against: str
    opponent: str
    """An evaluation opponent, or ``all`` (each seed's mean over every opponent)."""
    metric: Literal["win", "loss", "kill", "crash"] = "win"
    """A fraction of rounds in the ablation report's per-run scores."""
    expect: Literal["above", "below", "spans"]
    """Where the round's reading needs the interval: above or below 0, or spanning it (a
    reading that rests on a difference not being separated)."""
    reading: str
    """What the round said the difference means when its interval lies on that side."""

    @field_validator("algorithm")
    @classmethod
    def _known_algorithm(cls, value: str) -> str:
        return _known(value, ALGORITHM_ORDER, "algorithm")


PAPER_READING = "paper"
"""The paper-literal reading: the shipped configs, no overrides (readings.yaml)."""
# What a reading may not set: the budget of a run is its profile's.
_BUDGET_KEYS: tuple[str, ...] = ("timesteps", "checkpoint_every", "keep_checkpoints",
                                 "evaluation.opponents", "evaluation.rounds", "evaluation.seed")


def _without_budget(overrides: dict[str, Any], where: str) -> dict[str, Any]:
    """``overrides`` when none of them is a budget key, else the error naming them."""
    budget = sorted(set(overrides) & set(_BUDGET_KEYS))
    if budget:
        raise ValueError(f"{where}{budget}: a reading never sets the budget (the profile's)")
    return overrides


class Reading(StrictModel):
    """A named reading of the game (``readings.yaml``): ``--set`` overrides for every run of
    an experiment that names it, plus per-algorithm ones on top."""

    description: str = ""
    set: dict[str, Any] = Field(default_factory=dict)
    algorithms: dict[str, dict[str, Any]] = Field(default_factory=dict)

    @field_validator("set")
    @classmethod
    def _no_budget(cls, value: dict[str, Any]) -> dict[str, Any]:
        return _without_budget(value, "")

    @field_validator("algorithms")
    @classmethod
    def _known_algorithms(cls, value: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
        for name, overrides in value.items():
            _known(name, ALGORITHM_ORDER, "algorithm")
            _without_budget(overrides, f"{name}: ")
        return value

    def overrides(self, algo: str) -> dict[str, Any]:
        """Every override of this reading for ``algo``'s runs."""
        return {**self.set, **self.algorithms.get(algo, {})}


def _staged(key: str, stages: list[Any] | None) -> list[Any] | None:
    """A curriculum's ``[[step, stage], ...]``, its steps checked >= 0 and increasing."""
    steps = [step for step, _ in stages or []]
    if any(step < 0 for step in steps) or steps != sorted(steps):
        raise ValueError(f"{key}: steps must be >= 0 and increasing, got {steps}")
    return stages


class Experiment(StrictModel):
    """An experiment that trains runs: algorithms x scenarios (x variants), each over the
    profile's seeds."""

    name: str
    description: str = ""
    algorithms: list[str]
    scenarios: list[str]
    training_opponent: str
    timesteps: int = Field(gt=0)
    checkpoint_every: int = Field(gt=0)
    evaluation: Evaluation
    reading: str = PAPER_READING
    """The reading of ``readings.yaml`` its runs are trained under (``bench reproduce
    --reading`` replaces it); its variants apply on top."""
    variants: dict[str, Variant] = Field(default_factory=dict)
    keep_agents: list[str] | None = None
    """The variants whose best checkpoints ``bench report`` keeps under reports/agents/
    (None: every variant's)."""
    growth_of: list[str] | None = None
    """The variants whose win % by stage of training the ablation report tabulates (None:
    none): whether their budget is where the learning stops."""
    findings: list[Finding] = Field(default_factory=list)
    """The comparisons its rounds fixed before they ran, read in the reports beside the
    figures (:mod:`benchmark.reporting.findings`)."""

    @field_validator("variants")
    @classmethod
    def _variant_names(cls, value: dict[str, Variant]) -> dict[str, Variant]:
        for name in value:
            if not name or not all(c.isalnum() or c in "_-" for c in name):
                raise ValueError(f"variant name {name!r}: use letters, digits, '_' and '-'")
        return value

    @field_validator("variants")
    @classmethod
    def _references_are_variants(cls, value: dict[str, Variant]) -> dict[str, Variant]:
        for name, variant in value.items():
            unknown = sorted(set(variant.compared_with or []) - set(value))
            if unknown:
                raise ValueError(f"{name}.compared_with: unknown variants {unknown}; "
                                 f"allowed: {sorted(value)}")
        return value

    @field_validator("keep_agents", "growth_of")
    @classmethod
    def _named_are_variants(cls, value: list[str] | None,
                           info: ValidationInfo) -> list[str] | None:
        variants = info.data.get("variants") or {}
        unknown = sorted(set(value or []) - set(variants))
        if unknown:
            raise ValueError(f"unknown variants {unknown}; allowed: {sorted(variants)}")
        return value

    @field_validator("findings")
    @classmethod
    def _findings_name_runs(cls, value: list[Finding], info: ValidationInfo) -> list[Finding]:
        variants: dict[str, Variant] = info.data.get("variants") or {}
        evaluation = info.data.get("evaluation")
        opponents = ["all", *(evaluation.opponents if evaluation is not None else [])]
        algorithms = info.data.get("algorithms") or []
        for index, finding in enumerate(value):
            where = f"findings[{index}]"
            for key in ("variant", "against"):
                name = getattr(finding, key)
                if name not in variants:
                    raise ValueError(f"{where}.{key}: unknown variant {name!r}; allowed: "
                                     f"the experiment's variants")
                trains = variants[name].algorithms or algorithms
                if finding.algorithm not in trains:
                    raise ValueError(f"{where}.algorithm: {finding.algorithm!r} is not trained "
                                     f"by variant {name!r}; allowed: {', '.join(trains)}")
            if finding.variant == finding.against:
                raise ValueError(f"{where}: variant and against are both {finding.variant!r}")
            if finding.opponent not in opponents:
                raise ValueError(f"{where}.opponent: unknown opponent {finding.opponent!r}; "
                                 f"allowed: {', '.join(opponents)}")
        return value

    @property
    def trained_algorithms(self) -> list[str]:
        """Every algorithm some run trains: the experiment's and its variants' own, in the
        paper's order."""
        named = set(self.algorithms)
        for variant in self.variants.values():
            named.update(variant.algorithms or [])
        return [algo for algo in ALGORITHM_ORDER if algo in named]

    def variants_of(self, algo: str) -> list[str | None]:
        """The variants that train ``algo`` (``[None]``: the experiment has none)."""
        if not self.variants:
            return [None]
        return [name for name, variant in self.variants.items()
                if algo in (self.algorithms if variant.algorithms is None else variant.algorithms)]

    @field_validator("algorithms")
    @classmethod
    def _known_algorithms(cls, value: list[str]) -> list[str]:
        for name in value:
            _known(name, ALGORITHM_ORDER, "algorithm")
        return value

    @field_validator("scenarios")
    @classmethod
    def _known_scenarios(cls, value: list[str]) -> list[str]:
        for name in value:
            _check_scenario(name)
        return value

    @field_validator("training_opponent")
    @classmethod
    def _known_opponent(cls, value: str) -> str:
        return _known(value, EXPERT_NAMES, "opponent")

    @field_validator("reading")
    @classmethod
    def _known_reading(cls, value: str) -> str:
        return _known(value, list(load_readings()), "reading (paper_configs/readings.yaml)")


class Uses(StrictModel):
    experiment: str
    algorithms: list[str]
    scenarios: list[str]


class DerivedExperiment(StrictModel):
    """An experiment with no runs of its own, drawn from another's (Fig. 12 from Fig. 10's)."""

    name: str
    description: str = ""
    uses: Uses


KEEP_CHOICES: tuple[str, ...] = ("all", "best_and_last")


class Profile(StrictModel):
    description: str = ""
    timesteps: int | None = Field(default=None, gt=0)
    keep_checkpoints: Literal["all", "best_and_last"] = Field(
        "all", description="best_and_last: each checkpoint is evaluated as it is written and "
        "only the best and the last stay on disk")
    seeds: list[int] = Field(min_length=1)
    evaluation_rounds: int | None = Field(default=None, gt=0)
    checkpoint_every: int | None = Field(
        default=None, gt=0, description="replaces the experiment's checkpoint spacing (None: "
        "the experiment's own)")

    @field_validator("seeds")
    @classmethod
    def _non_negative(cls, value: list[int]) -> list[int]:
        if any(seed < 0 for seed in value):
            raise ValueError("seeds must be non-negative integers")
        return value


class RunConfig(StrictModel):
    """One run's resolved config, stored as its ``config.json``: everything that decides
    its numbers. Made by :func:`resolve_run`; read back by ``RunPaths.load_config``."""

    experiment: str
    variant: str | None = None
    """The experiment's variant (``variants`` of its file) the run was trained under."""
    reading: str | None = None
    """The reading of ``readings.yaml`` the run was trained under; None: ``paper`` (the
    shipped configs), also in a config stored before readings existed."""
    algo: str
    scenario: str
    """The run's label: the scenario's name, plus a digest of the game rules that differ
    from the shipped scenario of that name (:mod:`benchmark.experiments.game`)."""
    game: dict[str, Any] | None = None
    """Every rule of the game (``Game.as_config``); None in a config stored before the
    rules were recorded, which is then read by its scenario name."""
    seed: int
    profile: str
    env_id: Literal["TZSG3D-v0", "TZSG3D-Goal-v0"]
    opponent: str
    timesteps: int
    checkpoint_every: int
    minimax: bool
    hyperparams: dict[str, Any]
    evaluation: Evaluation
    opponent_curriculum: list[tuple[int, str]] | None = None
    """``[[from_timestep, opponent], ...]``: the training opponent from each step on
    (``opponent`` before the first); None: ``opponent`` throughout."""

    keep_checkpoints: Literal["all", "best_and_last"] | None = None
    """``best_and_last``: each checkpoint is evaluated as it is written and only the best
    (most wins against the expert) and the last stay on disk; None: every one is kept and
    evaluated after training. The same numbers either way."""
    n_envs: int | None = None
    """Training rounds played at once (SB3's ``DummyVecEnv``); None: one. Each step of
    the vector env is ``n_envs`` decisions, so SB3's ``train_freq`` counts ``n_envs``
    decisions per unit, and ``target_update_interval`` (in decisions) is applied at most
    once per env step: a hyperparameter of the run, not only of its speed."""
    posture_curriculum: list[tuple[int, dict[str, Any]]] | None = None
    """``[[from_timestep, {scenario key: value}], ...]``: training rounds from each step on
    start under the run's scenario with these overrides (``red.position_xyz_m``,
    ``randomize.enabled``, ...; an empty mapping: the scenario itself); None: the scenario
    throughout. Evaluation always plays the scenario itself."""
    learning_rate_final: float | None = None
    """The learning rate at the run's last decision: it falls linearly from the
    hyperparameters' ``learning_rate`` at the first (SB3's ``LinearSchedule`` on the run's
    progress); None: ``learning_rate`` throughout."""
    mixture_weights: dict[str, float] | None = None
    """``{member: weight}``: how often the training ``mixture`` draws each of its members
    (a member not named weighs 1, ``envs.experts.opponent.member_weights``); None: every
    member equally. Evaluation plays each opponent by name and is not affected."""

    @field_validator("mixture_weights")
    @classmethod
    def _mixture(cls, value: dict[str, float] | None) -> dict[str, float] | None:
        member_weights(value)
        return value

    @field_validator("posture_curriculum")
    @classmethod
    def _postures(cls, value: list[tuple[int, dict[str, Any]]] | None
                  ) -> list[tuple[int, dict[str, Any]]] | None:
        return _staged("posture_curriculum", value)

    @field_validator("opponent_curriculum")
    @classmethod
    def _curriculum(cls, value: list[tuple[int, str]] | None) -> list[tuple[int, str]] | None:
        for _, name in _staged("opponent_curriculum", value) or []:
            _known(name, EXPERT_NAMES, "opponent")
        return value

    @property
    def group(self) -> str:
        """The experiment's directory: ``<experiment>`` or ``<experiment>.<variant>``."""
        return self.experiment if self.variant is None else f"{self.experiment}.{self.variant}"

    def as_json(self) -> dict[str, Any]:
        """The config as ``config.json`` stores it (keys that are unset are left out, so
        configs stored before they existed compare equal)."""
        data = self.model_dump(mode="json")
        if data["evaluation"]["network"] is None:
            del data["evaluation"]["network"]
        for key in ("game", "variant", "reading", "opponent_curriculum", "posture_curriculum",
                    "keep_checkpoints", "n_envs", "learning_rate_final", "mixture_weights"):
            if data[key] is None:
                del data[key]
        return data

    @property
    def envs(self) -> int:
        """Training rounds played at once (``n_envs``, 1 when unset)."""
        return self.n_envs or 1

    def build_arguments(self) -> dict[str, Any]:
        """The keyword arguments of ``algos.build`` (``fc_before`` lists as tuples; the
        learning rate a schedule when ``learning_rate_final`` is set)."""
        arguments = _as_build_arguments(self.hyperparams)
        if self.learning_rate_final is not None:
            from stable_baselines3.common.utils import LinearSchedule  # training imports SB3

            arguments["learning_rate"] = LinearSchedule(
                float(arguments["learning_rate"]), float(self.learning_rate_final), 1.0)
        return arguments


class ConvergenceClaims(StrictModel):
    fig11: dict[str, int]
    fig10: dict[str, dict[str, int]]


class PaperResults(StrictModel):
    win_rate_vs_expert: dict[str, float]
    convergence_episode: ConvergenceClaims
    hardware: str = ""
    source: dict[str, str] = Field(default_factory=dict)


# -- loading -------------------------------------------------------------------------------
def read_yaml(path: Path) -> Any:
    """The YAML document at ``path`` (see :mod:`envs.config_files` for the number rules)."""
    return _read_yaml(path, ConfigError)


def validate_model(model: type[BaseModel], data: Any, source: Path | str) -> Any:
    return validate(model, data, source, ConfigError)


def _named(folder: str, name_or_path: str | os.PathLike[str]) -> Path:
    """``paper_configs/<folder>/<name>.yaml`` for a name, the path itself for a path."""
    return resolve_config(folder, name_or_path, folder[:-1], ConfigError)


def load_hyperparams(path: Path | str | None = None) -> HyperparamsFile:
    """``hyperparams.yaml``, every algorithm's merged arguments checked against its class."""

    source = Path(path) if path is not None else config_dir() / "hyperparams.yaml"
    parsed: HyperparamsFile = validate_model(HyperparamsFile, read_yaml(source), source)
    for name, entry in parsed.algorithms.items():
        cls = algos.ALGOS[name].algorithm_class(entry.minimax)
        try:
            algos.check_hyperparameters(name, cls, _as_build_arguments(parsed.merged(name)))
            algos.check_hyperparameter_types(cls, _as_build_arguments(parsed.merged(name)))
        except ValueError as error:
            raise ConfigError(f"{source}: field 'algorithms.{name}.hyperparams': {error}") from None
    return parsed


def load_experiment(name_or_path: str | os.PathLike[str]) -> Experiment | DerivedExperiment:
    """An experiment by name (``fig10``) or path."""
    source = _named("experiments", name_or_path)
    data = read_yaml(source)
    model = DerivedExperiment if isinstance(data, Mapping) and "uses" in data else Experiment
    return validate_model(model, data, source)


def list_experiments() -> list[str]:
    return sorted(path.stem for path in (config_dir() / "experiments").glob("*.yaml"))


def load_profiles(path: Path | str | None = None) -> dict[str, Profile]:
    source = Path(path) if path is not None else config_dir() / "profiles.yaml"
    data = read_yaml(source)
    if not isinstance(data, Mapping) or not data:
        raise ConfigError(f"{source}: expected a mapping of profile name -> profile")
    return {str(name): validate_model(Profile, body, f"{source}: profile {name!r}")
            for name, body in data.items()}


def load_profile(name: str, path: Path | str | None = None) -> Profile:
    profiles = load_profiles(path)
    if name not in profiles:
        raise ConfigError(f"--profile {name!r}: unknown profile; allowed: {', '.join(profiles)}")
    return profiles[name]


def load_readings(path: Path | str | None = None) -> dict[str, Reading]:
    """``readings.yaml``: every named reading, ``paper`` (no overrides) among them."""
    source = Path(path) if path is not None else config_dir() / "readings.yaml"
    data = read_yaml(source)
    if not isinstance(data, Mapping) or not data:
        raise ConfigError(f"{source}: expected a mapping of reading name -> reading")
    readings = {str(name): validate_model(Reading, body, f"{source}: reading {name!r}")
                for name, body in data.items()}
    paper = readings.get(PAPER_READING)
    if paper is None or paper.set or paper.algorithms:
        raise ConfigError(f"{source}: reading {PAPER_READING!r} must be present and set nothing "
                          "(it is the shipped configs)")
    return readings


def load_reading(name: str, path: Path | str | None = None) -> Reading:
    """One reading of ``readings.yaml`` by name (an unknown name names the allowed ones)."""
    readings = load_readings(path)
    if name not in readings:
        raise ConfigError(f"reading {name!r}: unknown; allowed: {', '.join(readings)} "
                          f"(paper_configs/readings.yaml)")
    return readings[name]


def reading_label(reading: str, scenario: str) -> str:
    """The run label (directory name) of the shipped ``scenario`` under ``reading`` and no
    other override: what a report shows as the posture's own name."""
    return _reading_label(reading, scenario, str(config_dir()))


@functools.lru_cache(maxsize=64)
def _reading_label(reading: str, scenario: str, configs: str) -> str:
    """:func:`reading_label`, once per config directory (``TZSG3D_CONFIG_DIR``)."""
    overrides = load_reading(reading).set if reading != PAPER_READING else {}
    try:
        game = resolve_game(scenario, {k: v for k, v in overrides.items()
                                       if k.startswith(GAME_PREFIXES)})
    except GameError as error:
        raise ConfigError(str(error)) from None
    return game.label()


def load_paper_results(path: Path | str | None = None) -> PaperResults:
    source = Path(path) if path is not None else config_dir() / "paper_results.yaml"
    return validate_model(PaperResults, read_yaml(source), source)


# -- resolving one run ------------------------------------------------------------------------
def _as_build_arguments(hyperparams: Mapping[str, Any]) -> dict[str, Any]:
    """YAML lists become the tuples the recurrent constructors expect (``fc_before``)."""
    out = dict(hyperparams)
    for key in ("fc_before", "fc_after"):
        if isinstance(out.get(key), list):
            out[key] = tuple(out[key])
    return out


def parse_overrides(pairs: Sequence[str]) -> dict[str, Any]:
    """``["key=value", ...]`` with values read as YAML (``5e-4``, ``true``, ``[64, 64]``; a
    quoted value stays a string)."""
    out: dict[str, Any] = {}
    for pair in pairs:
        key, sep, text = pair.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--set {pair!r}: expected KEY=VALUE")
        try:
            out[key.strip()] = parse_yaml(text)
        except yaml.YAMLError as error:
            raise ConfigError(f"--set {pair!r}: value is not valid YAML: "
                              f"{' '.join(str(error).split())}") from None
    return out


def _set_dotted(target: dict[str, Any], dotted: str, value: Any) -> None:
    parts = dotted.split(".")
    for part in parts[:-1]:
        nested = target.get(part)
        if not isinstance(nested, dict):
            nested = {}
            target[part] = nested
        target = nested
    target[parts[-1]] = value


def resolve_run(
    experiment: Experiment,
    algo: str,
    scenario: str,
    seed: int,
    profile_name: str,
    profile: Profile,
    hyperparams: HyperparamsFile,
    overrides: Mapping[str, Any] | None = None,
    variant: str | None = None,
    reading: str | None = None,
) -> RunConfig:
    """The config of one run (stored as its ``config.json``).

    The profile replaces the experiment's training budget and evaluation rounds, nothing
    else. ``overrides`` (from ``--set``) name a run key (``RUN_KEYS``) or a hyperparameter,
    bare or as ``hyperparams.NAME`` (nested: ``hyperparams.policy_kwargs.net_arch``), or a
    game rule (``scenario.weapon_zone.active``, ``aircraft.nz_max``; see
    :mod:`benchmark.experiments.game`). ``scenario`` is a name or a path; the config's
    ``scenario`` is the run's label (the name, plus a digest of the rules that differ from
    the shipped scenario of that name) and ``game`` holds every rule the run is trained
    under. ``reading`` (default: the experiment's own) names a reading of readings.yaml:
    its overrides come first, then those of ``variant`` (one of the experiment's variants),
    and ``overrides`` win over both.
    """

    if algo not in hyperparams.algorithms:
        raise ConfigError(f"algorithm {algo!r} has no entry in hyperparams.yaml; allowed: "
                          f"{', '.join(hyperparams.algorithms)}")
    reading = reading or experiment.reading
    layered = load_reading(reading).overrides(algo) if reading != PAPER_READING else {}
    if variant is not None:
        if variant not in experiment.variants:
            raise ConfigError(f"experiment {experiment.name!r}: unknown variant {variant!r}; "
                              f"allowed: {', '.join(experiment.variants)}")
        layered.update(experiment.variants[variant].set)
    overrides = {**layered, **(overrides or {})}
    game_keys = {key: overrides.pop(key) for key in list(overrides)
                 if key.startswith(GAME_PREFIXES)}
    try:
        game = resolve_game(scenario, game_keys)
    except GameError as error:
        raise ConfigError(str(error)) from None
    entry = hyperparams.algorithms[algo]
    config: dict[str, Any] = {
        "experiment": experiment.name,
        "variant": variant,
        "reading": None if reading == PAPER_READING else reading,
        "algo": algo,
        "scenario": game.label(),
        "game": game.as_config(),
        "seed": int(seed),
        "profile": profile_name,
        "env_id": entry.env_id,
        "opponent": experiment.training_opponent,
        "timesteps": profile.timesteps or experiment.timesteps,
        "checkpoint_every": profile.checkpoint_every or experiment.checkpoint_every,
        "minimax": entry.minimax,
        "hyperparams": hyperparams.merged(algo),
        "evaluation": {
            "opponents": list(experiment.evaluation.opponents),
            "rounds": profile.evaluation_rounds or experiment.evaluation.rounds,
            "seed": experiment.evaluation.seed,
            "network": experiment.evaluation.network,
        },
    }
    if profile.keep_checkpoints != "all":
        config["keep_checkpoints"] = profile.keep_checkpoints
    for key, value in overrides.items():
        if key in RUN_KEYS:
            _set_dotted(config, key, value)
        else:
            name = key.removeprefix("hyperparams.")
            _set_dotted(config["hyperparams"], name, value)
    _cap_exploration(config)
    _check_run(config)
    _check_postures(game, config.get("posture_curriculum"))
    cls = algos.ALGOS[algo].algorithm_class(bool(config["minimax"]))
    arguments = _as_build_arguments(config["hyperparams"])
    try:
        algos.check_hyperparameters(algo, cls, arguments)
        algos.check_hyperparameter_types(cls, arguments)
    except algos.HyperparameterTypeError as error:
        raise ConfigError(f"--set {error} (hyperparameter of {algo})") from None
    except ValueError as error:
        raise ConfigError(f"--set: {error}; or one of the run keys {', '.join(RUN_KEYS)}, "
                          f"or a game rule (scenario.KEY, aircraft.KEY)") from None
    try:
        return RunConfig.model_validate(config)
    except ValidationError as error:
        problems = "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}"
                             for e in error.errors())
        raise ConfigError(f"run config of {algo} on {scenario}: {problems}") from None


def _check_postures(game: Any, stages: Any) -> None:
    """Every stage of a posture curriculum must make a valid scenario of the run's game."""
    for _, overrides in stages or []:
        if not isinstance(overrides, Mapping):
            raise ConfigError(f"posture_curriculum: each stage is [step, {{scenario key: "
                              f"value}}], got {overrides!r}")
        try:
            apply_overrides(game.scenario, overrides)
        except ScenarioError as error:
            raise ConfigError(f"posture_curriculum: {' '.join(str(error).split())}") from None


def _cap_exploration(config: dict[str, Any]) -> None:
    """Resolve ``exploration_max_decisions`` into the stored ``exploration_fraction``.

    SB3 decays epsilon over a fraction of the run, so a longer budget would also explore
    longer; the cap keeps the decay within the first N decisions whatever the profile
    (``min(fraction, N / timesteps)``). The key is consumed here: the config stores the
    fraction the run trains with, so runs the cap leaves alone keep their identity."""
    cap = config.pop("exploration_max_decisions", None)
    if cap is None:
        return
    if not isinstance(cap, int) or isinstance(cap, bool) or cap <= 0:
        raise ConfigError(f"exploration_max_decisions: expected a positive integer, got {cap!r}")
    fraction = config["hyperparams"].get("exploration_fraction")
    if isinstance(fraction, bool) or not isinstance(fraction, int | float):
        raise ConfigError(f"exploration_max_decisions: needs a numeric exploration_fraction "
                          f"to cap, got exploration_fraction {fraction!r}")
    timesteps = config["timesteps"]
    if isinstance(timesteps, int) and not isinstance(timesteps, bool) and timesteps > 0:
        config["hyperparams"]["exploration_fraction"] = min(fraction, cap / timesteps)


def _check_run(config: Mapping[str, Any]) -> None:
    """Types and ranges of the run keys after overrides."""
    for key in ("timesteps", "checkpoint_every"):
        value = config[key]
        if not isinstance(value, int) or isinstance(value, bool) or value <= 0:
            raise ConfigError(f"{key}: expected a positive integer, got {value!r}")
    if not isinstance(config["minimax"], bool):
        raise ConfigError(f"minimax: expected true or false, got {config['minimax']!r}")
    n_envs = config.get("n_envs")
    if n_envs is not None:
        if not isinstance(n_envs, int) or isinstance(n_envs, bool) or n_envs <= 0:
            raise ConfigError(f"n_envs: expected a positive integer, got {n_envs!r}")
        for key in ("timesteps", "checkpoint_every"):
            if config[key] % n_envs:
                raise ConfigError(f"{key}: {config[key]} is not a multiple of n_envs {n_envs} "
                                  "(each step of the vector env is n_envs decisions)")
    final = config.get("learning_rate_final")
    if final is not None:
        start = config["hyperparams"].get("learning_rate")
        if isinstance(final, bool) or not isinstance(final, int | float) or final < 0:
            raise ConfigError(f"learning_rate_final: expected a number >= 0, got {final!r}")
        if isinstance(start, bool) or not isinstance(start, int | float):
            raise ConfigError(f"learning_rate_final: needs a constant learning_rate to fall "
                              f"from, got learning_rate {start!r}")
    if config.get("mixture_weights") is not None:
        stages = [config["opponent"], *(stage[1] for stage in config.get("opponent_curriculum")
                                        or [] if isinstance(stage, list | tuple))]
        if "mixture" not in stages:
            raise ConfigError(f"mixture_weights: no training stage plays the mixture (opponent "
                              f"and opponent_curriculum: {', '.join(map(str, stages))})")
    try:
        _known(config["opponent"], EXPERT_NAMES, "opponent")
        Evaluation.model_validate(config["evaluation"])
    except (ValueError, ValidationError) as error:
        raise ConfigError(f"evaluation/opponent: {error}") from None
