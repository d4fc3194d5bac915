"""Difficulty levels of the all-round expert: weaker by the amounts their data say, fixed
by the seed, and ordered in strength against the full expert."""

from __future__ import annotations

import numpy as np
import pytest

from envs.core import DogfightCore
from envs.experts import EXPERT_NAMES, make_opponent
from envs.experts.levels import EXPERT_LEVELS
from envs.layout import BLUE, RED


def decisions(level: str, rounds: int = 64, steps: int = 30, seed: int = 3) -> np.ndarray:
    """Actions of ``level`` (as blue) and of the full expert fed the same states."""
    core = DogfightCore("fig9c", n_rounds=rounds)
    core.reset(seeds=seed)
    weak = make_opponent(level, rounds, seed=seed, stream=1)
    full = make_opponent("expert", rounds, seed=seed, stream=1)
    red = make_opponent("pursuit", rounds, seed=seed)
    weak.reset(seeds=seed)
    full.reset(seeds=seed)
    out = []
    for _ in range(steps):
        chosen = weak.act(core, BLUE)
        reference = full.act(core, BLUE)
        out.append((chosen, reference))
        core.step(red.act(core, RED), chosen)
    return np.array(out)  # (steps, 2, rounds)


def test_levels_are_opponent_names() -> None:
    assert {"expert_1", "expert_2", "expert_3"} <= set(EXPERT_NAMES)
    noise = [EXPERT_LEVELS[name].noise for name in ("expert_1", "expert_2", "expert_3")]
    assert noise == sorted(noise, reverse=True)


def test_a_level_holds_its_choice_between_re_decisions() -> None:
    actions = decisions("expert_1")[:, 0]
    every = EXPERT_LEVELS["expert_1"].decision_every
    for start in range(0, actions.shape[0] - every + 1, every):
        block = actions[start:start + every]
        assert (block == block[0]).all()


def test_noise_replaces_about_the_stated_share_of_choices() -> None:
    """expert_3 re-decides every second; with prob. 0.1 a uniform manoeuvre replaces the
    expert's choice, which differs from it 6 times in 7."""
    pairs = decisions("expert_3", rounds=128, steps=40)
    # the level's own state machine sees the same states as the reference expert's
    share = float(np.mean(pairs[:, 0] != pairs[:, 1]))
    expected = EXPERT_LEVELS["expert_3"].noise * 6 / 7
    assert share == pytest.approx(expected, abs=0.03)


def test_the_same_seed_gives_the_same_choices() -> None:
    assert np.array_equal(decisions("expert_2"), decisions("expert_2"))
    assert not np.array_equal(decisions("expert_2", seed=3), decisions("expert_2", seed=4))


def test_lower_levels_lose_more_to_the_expert() -> None:
    """100 rounds from fig9c, red the full expert: it wins more against weaker levels."""
    wins = {}
    for level in ("expert_1", "expert"):
        core = DogfightCore("fig9c", n_rounds=100)
        core.reset(seeds=0)
        red = make_opponent("expert", 100, seed=0)
        blue = make_opponent(level, 100, seed=0, stream=1)
        red.reset(seeds=0)
        blue.reset(seeds=0)
        while not core.done.all():
            core.step(red.act(core, RED), blue.act(core, BLUE))
        wins[level] = int((core.outcome == 1).sum())
    assert wins["expert_1"] > wins["expert"] + 20


def test_the_mixture_plays_one_member_per_round_drawn_from_its_seed() -> None:
    from envs.experts.opponent import MIXTURE_MEMBERS, MixtureOpponent

    rounds = 400
    mixture = make_opponent("mixture", rounds, seed=0, stream=1)
    assert isinstance(mixture, MixtureOpponent)
    mixture.reset(seeds=11)
    counts = np.bincount(mixture.choice, minlength=len(MIXTURE_MEMBERS))
    assert counts.min() > 20  # every member drawn, about uniformly
    again = make_opponent("mixture", rounds, seed=5, stream=1)
    again.reset(seeds=11)
    assert np.array_equal(again.choice, mixture.choice)  # the round's seed decides
    again.reset(seeds=12)
    assert not np.array_equal(again.choice, mixture.choice)
    core = DogfightCore("fig9c", n_rounds=rounds)
    core.reset(seeds=11)
    actions = mixture.act(core, BLUE)
    for k, name in enumerate(MIXTURE_MEMBERS):
        member = make_opponent(name, rounds, seed=0, stream=1)
        member.reset(seeds=11)
        chosen = mixture.choice == k
        assert np.array_equal(actions[chosen], member.act(core, BLUE)[chosen]), name


def test_mixture_weights_set_how_often_each_member_is_drawn() -> None:
    from envs.experts.opponent import MIXTURE_MEMBERS, MixtureOpponent

    rounds = 4000
    uniform = make_opponent("mixture", rounds, seed=3)
    equal = make_opponent("mixture", rounds, seed=3,
                          mixture_weights=dict.fromkeys(MIXTURE_MEMBERS, 2.0))
    assert np.array_equal(uniform.choice, equal.choice)  # equal weights: the uniform draw
    weighted = make_opponent("mixture", rounds, seed=3, mixture_weights={"straight": 3})
    assert isinstance(weighted, MixtureOpponent)
    share = np.bincount(weighted.choice, minlength=len(MIXTURE_MEMBERS)) / rounds
    expected = np.array([3.0, *[1.0] * (len(MIXTURE_MEMBERS) - 1)]) / (len(MIXTURE_MEMBERS) + 2)
    # 4 binomial standard errors at most (0.0072 for 3/10, 0.0052 for 1/10)
    assert np.all(np.abs(share - expected) < 4 * np.sqrt(expected * (1 - expected) / rounds))
    only = make_opponent("mixture", 50, seed=1, mixture_weights={
        name: 0.0 for name in MIXTURE_MEMBERS if name != "evade"})
    assert set(only.choice) == {MIXTURE_MEMBERS.index("evade")}  # weight 0: never drawn
    with pytest.raises(ValueError, match="unknown member 'ace'; allowed: straight"):
        make_opponent("mixture", mixture_weights={"ace": 1})
    with pytest.raises(ValueError, match="mixture_weights.random: expected a finite number"):
        make_opponent("mixture", mixture_weights={"random": -1})
    with pytest.raises(ValueError, match="at least one member"):
        make_opponent("mixture", mixture_weights=dict.fromkeys(MIXTURE_MEMBERS, 0))
