"""The algorithms compared in the paper's Table 3, behind one registry.

``ALGOS`` maps a name to an :class:`AlgoSpec` (algorithm class and default policy);
:func:`build` instantiates one on an env, with or without the minimax head:

======================  =====================================  ==============================
name                    algorithm (``minimax=False``)          with ``minimax=True``
======================  =====================================  ==============================
``dqn``                 SB3 ``DQN``, untouched                 ``algos.minimax_dqn.MinimaxDQN``
``ddqn``                ``algos.ddqn.DDQN``                    ``algos.minimax_dqn.MinimaxDDQN``
``dueling_dqn``         SB3 ``DQN`` + ``DuelingDQNPolicy``     ``MinimaxDQN`` + dueling policy
``lstm_dqn``            ``algos.lstm_dqn.LSTMDQN``             same class, ``minimax=True``
``lstm_dqn_her``        ``algos.lstm_dqn_her.LSTMDQNHER``      same class, ``minimax=True``
======================  =====================================  ==============================

``dueling_dqn`` keeps DQN's target (not DDQN's), so that every row of Table 3 differs
from plain DQN in one ingredient; ``build("ddqn", env, policy=DuelingDQNPolicy)`` gives
the double-dueling combination. Classes are imported on first use, so importing this
package stays cheap and does not need the recurrent modules.
"""

from __future__ import annotations

import importlib
import inspect
from dataclasses import dataclass
from typing import Any

import gymnasium as gym

__all__ = ["ALGOS", "AlgoSpec", "HyperparameterTypeError", "build", "check_hyperparameter_types",
           "check_hyperparameters"]


def _resolve(ref: str) -> Any:
    """``"package.module:Name"`` -> the object; anything else is returned unchanged."""
    if ":" not in ref:
        return ref
    module_name, attr = ref.split(":", 1)
    return getattr(importlib.import_module(module_name), attr)


@dataclass(frozen=True)
class AlgoSpec:
    """One registry entry: algorithm class and policies, as lazy ``"module:Name"`` references.

    A policy reference without ``:`` is an SB3 policy alias (``"MlpPolicy"``) that the
    algorithm class resolves itself. ``minimax_cls_ref`` is the class used with the minimax
    head; ``None`` means the class itself takes ``minimax=True`` (the recurrent ones).
    """

    name: str
    cls_ref: str
    policy_ref: str
    multi_input_policy_ref: str
    minimax_cls_ref: str | None = None
    minimax_policy_ref: str | None = None
    minimax_multi_input_policy_ref: str | None = None
    description: str = ""

    @property
    def cls(self) -> type:
        """The algorithm class (imported on first access)."""
        return _resolve(self.cls_ref)

    @property
    def policy(self) -> Any:
        """Default policy for flat (Box) observations: a class or an SB3 alias string."""
        return _resolve(self.policy_ref)

    def algorithm_class(self, minimax: bool = False) -> type:
        """The class :func:`build` instantiates."""
        if minimax and self.minimax_cls_ref is not None:
            return _resolve(self.minimax_cls_ref)
        return self.cls

    def policy_for(self, observation_space: gym.Space, minimax: bool = False) -> Any:
        """Default policy for this observation space (``Dict`` gets the multi-input one)."""
        multi_input = isinstance(observation_space, gym.spaces.Dict)
        if minimax and self.minimax_cls_ref is not None:
            ref = self.minimax_multi_input_policy_ref if multi_input else self.minimax_policy_ref
        else:
            ref = self.multi_input_policy_ref if multi_input else self.policy_ref
        assert ref is not None, f"registry entry {self.name!r} lacks a minimax policy"
        return _resolve(ref)


ALGOS: dict[str, AlgoSpec] = {
    spec.name: spec
    for spec in (
        AlgoSpec(
            name="dqn",
            cls_ref="stable_baselines3:DQN",
            policy_ref="MlpPolicy",
            multi_input_policy_ref="MultiInputPolicy",
            minimax_cls_ref="algos.minimax_dqn:MinimaxDQN",
            minimax_policy_ref="MlpPolicy",
            minimax_multi_input_policy_ref="MultiInputPolicy",
            description="DQN (Mnih et al., 2015), Stable-Baselines3 as is",
        ),
        AlgoSpec(
            name="ddqn",
            cls_ref="algos.ddqn:DDQN",
            policy_ref="MlpPolicy",
            multi_input_policy_ref="MultiInputPolicy",
            minimax_cls_ref="algos.minimax_dqn:MinimaxDDQN",
            minimax_policy_ref="MlpPolicy",
            minimax_multi_input_policy_ref="MultiInputPolicy",
            description="Double DQN: online net picks the next action, target net values it",
        ),
        AlgoSpec(
            name="dueling_dqn",
            cls_ref="stable_baselines3:DQN",
            policy_ref="algos.dueling:DuelingDQNPolicy",
            multi_input_policy_ref="algos.dueling:MultiInputDuelingDQNPolicy",
            minimax_cls_ref="algos.minimax_dqn:MinimaxDQN",
            minimax_policy_ref="DuelingMlpPolicy",
            minimax_multi_input_policy_ref="DuelingMultiInputPolicy",
            description="Dueling network (value + mean-zero advantage) with DQN's target",
        ),
        AlgoSpec(
            name="lstm_dqn",
            cls_ref="algos.lstm_dqn:LSTMDQN",
            policy_ref="MlpLstmPolicy",
            multi_input_policy_ref="MultiInputLstmPolicy",
            description="FC -> LSTM -> FC Q-network trained on stored sequences (paper Fig. 7)",
        ),
        AlgoSpec(
            name="lstm_dqn_her",
            cls_ref="algos.lstm_dqn_her:LSTMDQNHER",
            policy_ref="MultiInputLstmPolicy",
            multi_input_policy_ref="MultiInputLstmPolicy",
            description="LSTM-DQN on goal-conditioned observations with HER relabelling",
        ),
    )
}


def build(name: str, env: Any, minimax: bool = False, **hyperparams: Any) -> Any:
    """Instantiate algorithm ``name`` on ``env`` (a gymnasium env, a VecEnv or an env id).

    :param minimax: add the minimax head (Q over joint actions, matrix-game target,
        maximin acting); the env must report ``info["opponent_action"]``.
    :param hyperparams: the algorithm's constructor arguments (``policy`` overrides the
        registry's default policy; ``n_opponent_actions`` only with ``minimax=True``).
    :raises ValueError: unknown algorithm or hyperparameter, naming the allowed ones.
    """
    if name not in ALGOS:
        raise ValueError(f"unknown algorithm {name!r}; allowed: {', '.join(ALGOS)}")
    spec = ALGOS[name]
    if not minimax and "n_opponent_actions" in hyperparams:
        raise ValueError(f"{name}: n_opponent_actions only applies with minimax=True")
    if isinstance(env, str):
        env = gym.make(env)
    cls = spec.algorithm_class(minimax)
    policy = hyperparams.pop("policy", None)
    if policy is None:
        policy = spec.policy_for(env.observation_space, minimax)
    if minimax and spec.minimax_cls_ref is None:
        hyperparams["minimax"] = True
    check_hyperparameters(name, cls, hyperparams)
    return cls(policy, env, **hyperparams)


def check_hyperparameters(name: str, cls: type, hyperparams: dict[str, Any]) -> None:
    """Reject unknown constructor arguments of ``cls`` with the list of allowed ones.

    Public so that config loaders can fail on a bad name before any training starts.
    """
    allowed: set[str] = set()
    for klass in cls.__mro__:
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        params = inspect.signature(init).parameters.values()
        allowed.update(
            p.name
            for p in params
            if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and not p.name.startswith("_")
        )
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            break
    else:
        return  # the chain accepts **kwargs to the end: let the class decide
    allowed -= {"self", "policy", "env"}
    unknown = sorted(set(hyperparams) - allowed)
    if unknown:
        raise ValueError(
            f"{name} ({cls.__name__}): unknown hyperparameter(s) {unknown}; "
            f"allowed: {', '.join(sorted(allowed))}"
        )


class HyperparameterTypeError(ValueError):
    """A hyperparameter's value does not fit its constructor annotation; ``key`` names it."""

    def __init__(self, key: str, value: Any, expected: str) -> None:
        super().__init__(f"{key}={value!r}: expected {expected}")
        self.key = key


def check_hyperparameter_types(cls: type, hyperparams: dict[str, Any]) -> None:
    """Check each value against the annotation of the constructor argument it goes to, so
    that ``learning_rate="abc"`` fails here in one line rather than inside training.

    Values are only checked, never converted; an annotation pydantic cannot express (an
    arbitrary class) checks ``isinstance``, and one that cannot be resolved is skipped.
    """
    from pydantic import ConfigDict, TypeAdapter, ValidationError

    annotations: dict[str, Any] = {}
    for klass in reversed(cls.__mro__):
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        try:
            parameters = inspect.signature(init, eval_str=True).parameters
        except (NameError, TypeError, SyntaxError):
            continue
        annotations.update({key: p.annotation for key, p in parameters.items()
                            if p.annotation is not inspect.Parameter.empty})
    for key, value in hyperparams.items():
        annotation = annotations.get(key)
        if annotation is None or annotation is Any:
            continue
        try:
            adapter = TypeAdapter(annotation, config=ConfigDict(arbitrary_types_allowed=True))
        except Exception:  # noqa: BLE001 - pydantic cannot express it: nothing to check
            continue
        try:
            adapter.validate_python(value)
        except ValidationError:
            raise HyperparameterTypeError(key, value, _type_name(annotation)) from None


def _type_name(annotation: Any) -> str:
    text = getattr(annotation, "__name__", None) if isinstance(annotation, type) else None
    text = text or str(annotation)
    return text.replace("typing.", "").replace("collections.abc.", "")
