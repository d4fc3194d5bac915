"""Matches (``bench play``): rounds between two policies in one batched core, the score.

All ``--rounds`` rounds are stepped together in one :class:`~envs.core.DogfightCore`; round
``i`` is seeded ``--seed + i`` (the core's sensor stream), and each side's opponent object
draws from its own stream derived from the same seed, so a seed fixes every number printed.

    bench play --scenario fig9c --red expert --blue pursuit --rounds 100 --seed 0
    bench play --scenario fig9a --red expert --blue evade --acmi round0.acmi --json -
    bench play --report reports/experts.md      # regenerate the experts report
    bench play --red agent:agents/her --blue expert   # a kept agent (benchmark.matches.agents)
    bench play --red agent:agents/her --blue straight --trace round0.csv   # decision by decision

``--report`` plays the whole match-up table of ``reports/experts.md`` (red ``expert``
against every built-in opponent from each posture, and the kill rates of expert match-ups
under every weapon-zone variant) and writes it as Markdown.
"""

from __future__ import annotations

import datetime as dt
import math
import sys
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from benchmark.matches.agents import Agent, load_agent
from benchmark.matches.trace import RoundTrace
from benchmark.reporting.report_file import markdown_table
from envs.core import DogfightCore
from envs.experts import ExpertTuning, Opponent, make_opponent
from envs.layout import BLUE, RED
from envs.outcomes import (
    BLUE_WIN,
    DRAW,
    END_REASONS,
    REASON_CRASH,
    REASON_KILL,
    RED_WIN,
)
from envs.round_recorder import RoundRecorder
from envs.scenario import (
    Randomization,
    Scenario,
    ScenarioError,
    apply_overrides,
    load_scenario,
)

SIDE_NAMES = ("red", "blue")
AGENT_PREFIX = "agent:"
"""A player named ``agent:PATH`` is the kept agent in directory PATH (``load_agent``)."""
POSTURES: tuple[str, ...] = ("fig9a", "fig9b", "fig9c")
POSTURE_SPREAD = Randomization(enabled=True, position_m=200.0, altitude_m=100.0,
                               heading_deg=5.0, speed_mps=10.0)
"""How far ``--perturbed`` moves each side's initial state, uniformly and independently per
round (drawn from the round's seed): small beside the 1 km weapon zone and its 15 deg cone,
so a perturbed posture is still the paper's, but enough that 100 rounds against an
opponent that draws nothing from the seed (``straight``) are not one trajectory replayed."""
REPORT_OPPONENTS: tuple[str, ...] = ("straight", "random", "pursuit", "evade", "expert")
KILL_RATE_MATCHUPS: tuple[tuple[str, str], ...] = (
    ("expert", "expert"),
    ("expert", "pursuit"),
    ("expert", "evade"),
    ("pursuit", "pursuit"),
    ("pursuit", "evade"),
)


@dataclass
class MatchResult:
    """Per-round outcomes of one match and the counts derived from them."""

    scenario: str
    red: str
    blue: str
    seed: int
    weapon_zone: str
    outcome: np.ndarray  # (N,) outcome codes of envs.outcomes
    end_reason: np.ndarray  # (N,) indices into END_REASONS
    length_s: np.ndarray  # (N,) game time at the end of each round
    hits: np.ndarray  # (N, 2) hits scored by red, blue
    wall_s: float = 0.0
    record: Any = field(default=None, repr=False)  # tacview RoundRecord of one round
    trace: RoundTrace | None = field(default=None, repr=False)  # one round, decision by decision

    @property
    def rounds(self) -> int:
        return int(self.outcome.shape[0])

    def wins(self, side: int) -> int:
        return int(np.sum(self.outcome == (RED_WIN if side == RED else BLUE_WIN)))

    def crashes(self, side: int) -> int:
        """Rounds this side lost by going below the hard deck."""
        lost = self.outcome == (BLUE_WIN if side == RED else RED_WIN)
        return int(np.sum(lost & (self.end_reason == REASON_CRASH)))

    @property
    def draws(self) -> int:
        return int(np.sum(self.outcome == DRAW))

    @property
    def kills(self) -> int:
        """Rounds that ended with a side's health shot to 0."""
        return int(np.sum(self.end_reason == REASON_KILL))

    def kills_by(self, side: int) -> int:
        """Rounds this side won by shooting the opponent's health to 0."""
        won = self.outcome == (RED_WIN if side == RED else BLUE_WIN)
        return int(np.sum(won & (self.end_reason == REASON_KILL)))

    @property
    def kill_rate(self) -> float:
        return self.kills / self.rounds

    def reason_counts(self) -> dict[str, int]:
        return {
            name: int(np.sum(self.end_reason == code))
            for code, name in enumerate(END_REASONS)
            if name != "ongoing"
        }

    def summary(self) -> dict[str, Any]:
        """Everything printed, as plain JSON-able values."""
        return {
            "scenario": self.scenario,
            "red": self.red,
            "blue": self.blue,
            "rounds": self.rounds,
            "seed": self.seed,
            "weapon_zone": self.weapon_zone,
            "red_wins": self.wins(RED),
            "blue_wins": self.wins(BLUE),
            "draws": self.draws,
            "red_crashes": self.crashes(RED),
            "blue_crashes": self.crashes(BLUE),
            "kills": self.kills,
            "kill_rate": self.kill_rate,
            "mean_length_s": float(np.mean(self.length_s)),
            "red_hits": int(self.hits[:, RED].sum()),
            "blue_hits": int(self.hits[:, BLUE].sum()),
            "end_reasons": self.reason_counts(),
        }


def resolve_scenario(name_or_path: str, weapon_zone: str | None = None) -> Scenario:
    """The scenario, with ``weapon_zone.active`` switched when a variant is named."""
    scenario = load_scenario(name_or_path)
    if weapon_zone is None:
        return scenario
    variants = sorted(scenario.weapon_zone.variants)
    if weapon_zone not in variants:
        raise ScenarioError(
            f"--weapon-zone {weapon_zone!r} is not a variant of scenario {scenario.name!r}; "
            f"allowed: {', '.join(variants)}"
        )
    return apply_overrides(scenario, {"weapon_zone.active": weapon_zone})


def with_posture(scenario: Scenario, posture: str) -> Scenario:
    """``scenario``'s game rules from the initial posture (both sides' ``red``/``blue``
    sections) of scenario ``posture``, a name or YAML path: a kept agent's own game played
    from postures it was not trained on."""
    start = load_scenario(posture)
    return scenario.model_copy(update={"red": start.red, "blue": start.blue,
                                       "name": f"{scenario.name}@{start.name}"})


def perturbed(scenario: Scenario) -> Scenario:
    """``scenario`` with each round's initial states moved by up to :data:`POSTURE_SPREAD`."""
    return scenario.model_copy(update={"randomize": POSTURE_SPREAD,
                                       "name": f"{scenario.name}+perturbed"})


def spread_words() -> str:
    """:data:`POSTURE_SPREAD` in words, as help texts, report headers and kept scores say it."""
    s = POSTURE_SPREAD
    return (f"{s.position_m:g} m in x and y, {s.altitude_m:g} m in height, "
            f"{s.heading_deg:g} deg in heading and {s.speed_mps:g} m/s in speed")


def posture_label(posture: str, moved: bool) -> str:
    """A report row's name for ``posture``, perturbed or not."""
    return f"{posture} perturbed" if moved else posture


def play_match(
    scenario: Scenario | str,
    red: Any = "expert",
    blue: Any = "pursuit",
    rounds: int = 100,
    seed: int = 0,
    weapon_zone: str | None = None,
    record_round: int | None = None,
    backend: str = "numba",
    record_rate_hz: float = 10.0,
    aircraft: Any = None,
    trace_round: int | None = None,
) -> MatchResult:
    """Play ``rounds`` rounds at once; red and blue are expert names, ``agent:PATH``,
    callables or opponent objects (see :func:`make_player`).

    ``record_round`` keeps that round as a Tacview record at ``record_rate_hz`` frames per
    second (``envs.round_recorder``). ``trace_round`` keeps a per-decision table of that
    round (``benchmark.matches.trace``). ``aircraft`` replaces the scenario's own limits.
    """

    if rounds < 1:
        raise ValueError(f"rounds must be >= 1, got {rounds}")
    if record_round is not None and not 0 <= record_round < rounds:
        raise ValueError(f"the recorded round must be in 0..{rounds - 1}, got {record_round}")
    if trace_round is not None and not 0 <= trace_round < rounds:
        raise ValueError(f"the traced round must be in 0..{rounds - 1}, got {trace_round}")
    if isinstance(scenario, str):
        scenario = resolve_scenario(scenario, weapon_zone)
    elif weapon_zone is not None:
        scenario = apply_overrides(scenario, {"weapon_zone.active": weapon_zone})
    start = time.perf_counter()
    core = DogfightCore(scenario, n_rounds=rounds, backend=backend, aircraft=aircraft)
    seeds = seed + np.arange(rounds)
    core.reset(seeds=seeds)
    players = [make_player(red, rounds, seed, stream=RED),
               make_player(blue, rounds, seed, stream=BLUE)]
    for player in players:
        player.reset(seeds=seeds)
    recorder = (
        RoundRecorder(core, record_round, record_rate_hz) if record_round is not None else None
    )
    trace = RoundTrace(trace_round) if trace_round is not None else None
    hits = np.zeros((rounds, 2), dtype=np.int64)
    while not core.done.all():
        red_action, blue_action = players[RED].act(core, RED), players[BLUE].act(core, BLUE)
        was_done = bool(core.done[trace_round]) if trace is not None else True
        result = core.step(red_action, blue_action)
        hits += result.hits
        if recorder is not None:
            recorder.add(result, red_action, blue_action)
        if trace is not None:
            trace.add(core, result, red_action, blue_action, was_done)
    return MatchResult(
        scenario=scenario.name,
        red=_label(players[RED] if is_agent(red) else red),
        blue=_label(players[BLUE] if is_agent(blue) else blue),
        seed=seed,
        weapon_zone=scenario.weapon_zone.active,
        outcome=core.outcome.copy(),
        end_reason=core.end_reason.copy(),
        length_s=core.time_s.copy(),
        hits=hits,
        wall_s=time.perf_counter() - start,
        record=recorder.record() if recorder is not None else None,
        trace=trace,
    )


def is_agent(player: Any) -> bool:
    """Whether ``player`` names a kept agent (``agent:PATH``)."""
    return isinstance(player, str) and player.startswith(AGENT_PREFIX)


def agent_game(player: str) -> tuple[Scenario, Any]:
    """``(scenario, aircraft)`` the agent ``agent:PATH`` was trained in, from the scenario's
    own posture (a ``randomize`` section turned off, as its evaluation played)."""
    return own_game(load_agent(player.removeprefix(AGENT_PREFIX)))


def own_game(agent: Agent) -> tuple[Scenario, Any]:
    """:func:`agent_game` of an agent already loaded."""
    game = agent.game
    scenario = game.scenario
    if scenario.randomize.enabled:
        scenario = apply_overrides(scenario, {"randomize.enabled": False})
    return scenario, game.aircraft


def make_player(player: Any, rounds: int, seed: int = 0, stream: int = 0,
                scenario: Scenario | None = None, aircraft: Any = None) -> Opponent:
    """The opponent object of one side: ``agent:PATH`` loads that agent (checked against
    ``scenario`` when given, else against the core on its first move), anything else is
    ``envs.experts.make_opponent``'s (``stream`` keeps the two sides' draws apart)."""
    if not is_agent(player):
        return make_opponent(player, rounds, seed, stream=stream)
    agent = load_agent(player.removeprefix(AGENT_PREFIX))
    if scenario is not None:
        agent.check_game(scenario, aircraft)
    return agent.as_opponent(rounds)


def _label(player: Any) -> str:
    if isinstance(player, str):
        return player
    name = getattr(player, "name", None)
    return name if isinstance(name, str) else getattr(player, "__name__", type(player).__name__)


def build_report(rounds: int = 100, seed: int = 0, progress: bool = True) -> str:
    """The Markdown of ``reports/experts.md``: every match played afresh."""
    started = time.perf_counter()
    lines = [
        "# Expert opponents: match-ups and weapon-zone calibration",
        "",
        "Generated by `bench play --report reports/experts.md "
        f"--rounds {rounds} --seed {seed}` on "
        f"{dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M} UTC. Each match plays {rounds} "
        f"rounds seeded {seed}..{seed + rounds - 1} in one batched core; W/L/D are red's "
        "wins, losses and draws, crashes count the rounds a side lost below the hard deck.",
        "",
        "## Red `expert` against each opponent, from each posture (default weapon zone)",
        "",
    ]
    rows = []
    mean_wins: dict[str, list[int]] = {}
    for posture in POSTURES:
        for blue in REPORT_OPPONENTS:
            r = play_match(posture, "expert", blue, rounds, seed)
            _progress(progress, r)
            mean_wins.setdefault(blue, []).append(r.wins(RED))
            rows.append([posture, blue, r.weapon_zone, r.wins(RED), r.wins(BLUE), r.draws,
                         r.crashes(RED), r.crashes(BLUE), f"{np.mean(r.length_s):.1f}",
                         _reasons(r)])
    lines += markdown_table(["posture", "blue", "zone", "W", "L", "D", "red crashes",
                             "blue crashes", "mean length (s)", "end reasons"], rows)
    lines += ["", "Mean red wins over the three postures: " + ", ".join(
        f"{b} {np.mean(w):.1f}" for b, w in mean_wins.items()) + ".", ""]

    lines += ["## Kill rates of expert match-ups under each weapon zone", "",
              "Kill rate = share of rounds that end with a side's health shot to 0 "
              "(docs/reading.md §5 asks for a calibrated zone when expert-vs-expert play under the "
              "literal zone kills in fewer than 20 % of rounds).", ""]
    rows = []
    expert_kills: dict[str, list[int]] = {}
    for posture in POSTURES:
        variants = sorted(load_scenario(posture).weapon_zone.variants)
        for red, blue in KILL_RATE_MATCHUPS:
            for variant in variants:
                r = play_match(posture, red, blue, rounds, seed, weapon_zone=variant)
                _progress(progress, r)
                if (red, blue) == ("expert", "expert"):
                    expert_kills.setdefault(variant, []).append(r.kills)
                rows.append([posture, f"{red} vs {blue}", variant, f"{r.kill_rate:.2f}",
                             r.wins(RED), r.wins(BLUE), r.draws, r.crashes(RED) + r.crashes(BLUE),
                             f"{np.mean(r.length_s):.1f}"])
    lines += markdown_table(["posture", "red vs blue", "zone", "kill rate", "W", "L", "D",
                             "crashes", "mean length (s)"], rows)
    lines += ["", "Expert vs expert over the three postures "
              f"({len(POSTURES) * rounds} rounds): " + ", ".join(
                  f"{v} {sum(k) / (len(k) * rounds):.3f} ({', '.join(str(x) for x in k)} kills)"
                  for v, k in expert_kills.items()) + ".", ""]
    lines += ["", f"Total wall time {time.perf_counter() - started:.0f} s.", ""]
    lines += _report_notes()
    return "\n".join(lines)


def _report_notes() -> list[str]:
    tuning = ExpertTuning()
    return [
        "## How the experts decide",
        "",
        "All experts (`envs/experts/`) see only their own true state and their latest sensor "
        "frame of the opponent (never its true state or bank). `pursuit`, `evade` and "
        "`expert` score each of the 7 manoeuvres by flying it for "
        f"{tuning.lookahead_s:g} s with the game's control law, then holding trim for "
        f"{tuning.hold_s:g} s (internal steps of {tuning.substep_s:g} s and "
        f"{tuning.hold_substep_s:g} s), the opponent flown straight ahead from its sensed "
        "state, and take the best score:",
        "",
        "- `pursuit`: nose on a lead point (lead beyond "
        f"{tuning.lead_range_m / 1000:g} km), lift vector on it; floor recovery.",
        "- `evade`: keep the threat's nose off (aspect), lift vector out of its line of fire, "
        "speed held near 300 m/s; floor recovery.",
        "- `expert`: a state machine, neutral / offensive / defensive / floor recovery, "
        "switching on ATA, AA, range, altitude (a roll-upright-and-pull recovery estimate) "
        "and specific energy; each state has its own weights (nose on target, aspect, lift "
        "vector, firing solution, closing speed, floor), and it dashes at full speed when "
        f"farther than {tuning.dash_range_m / 1000:.1f} km with its nose within "
        f"{math.degrees(tuning.dash_ata_rad):.0f} deg of the target.",
        "",
        "The expert's weights come from a search on seeds 3000 and up, checked on seeds "
        "5000 and up; the tables above use seeds from 0, which the search never saw. The "
        "game rules and the weapon zones were not touched.",
        "",
        "Observation on the game model: the normal load factor limit does not depend on "
        "speed (no lift limit) and there is no drag, so a slower aircraft turns tighter at no "
        "cost; the look-ahead experts (`pursuit` included) discover this and slow down in "
        "close fights, often to the 80 m/s speed floor. A learned policy can exploit the "
        "same thing.",
        "",
    ]


def _reasons(result: MatchResult) -> str:
    return ", ".join(f"{k} {v}" for k, v in result.reason_counts().items() if v)


def _progress(enabled: bool, r: MatchResult) -> None:
    if enabled:
        print(f"  {r.scenario} {r.red} vs {r.blue} [{r.weapon_zone}]: W {r.wins(RED)} "
              f"L {r.wins(BLUE)} D {r.draws} ({r.wall_s:.1f} s)", file=sys.stderr, flush=True)
