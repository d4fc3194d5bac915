"""``bench play``: rounds between two policies, their score, and the experts' report.

A side is an expert (``envs.experts.EXPERT_NAMES``) or a kept agent, ``agent:PATH``
(a directory written by ``benchmark.matches.agents.export_agent``, or its ``model.zip``).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable

import numpy as np
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from benchmark.experiments.runs import ACTING_NETWORKS
from benchmark.matches.agent_postures import AGENT_OPPONENTS, build_agent_postures_report
from benchmark.matches.play import (
    AGENT_PREFIX,
    SIDE_NAMES,
    MatchResult,
    agent_game,
    build_report,
    is_agent,
    make_player,
    perturbed,
    play_match,
    resolve_scenario,
    spread_words,
    with_posture,
)
from benchmark.matches.run_postures import build_runs_postures_report
from benchmark.matches.trace import write_trace
from envs.experts import EXPERT_NAMES
from envs.files import write_atomic
from envs.layout import BLUE, RED
from envs.round_recorder import steps_per_frame
from envs.scenario import ScenarioError, apply_overrides
from envs.tacview import write_acmi


# ---------------------------------------------------------------------------- output
def render_match(result: MatchResult) -> None:
    """Print the score as a rich table and a few lines."""

    table = Table(
        title=(f"{result.scenario}: red {escape(result.red)} vs blue {escape(result.blue)}, "
               f"{result.rounds} rounds, seed {result.seed}, "
               f"weapon zone {result.weapon_zone}")
    )
    for column in ("side", "policy", "wins", "losses", "draws", "crashes", "hits scored"):
        table.add_column(column, justify="left" if column in ("side", "policy") else "right",
                         overflow="fold" if column == "policy" else "ellipsis")
    for side, name in ((RED, result.red), (BLUE, result.blue)):
        table.add_row(
            SIDE_NAMES[side], escape(name), str(result.wins(side)), str(result.wins(1 - side)),
            str(result.draws), str(result.crashes(side)), str(int(result.hits[:, side].sum())),
        )
    console = Console()
    console.print(table)
    reasons = ", ".join(f"{k} {v}" for k, v in result.reason_counts().items() if v)
    console.print(
        f"mean round length {np.mean(result.length_s):.1f} s | kill rate "
        f"{result.kill_rate:.2f} ({result.kills}/{result.rounds}) | crashes red "
        f"{result.crashes(RED)}, blue {result.crashes(BLUE)} | end reasons: {reasons} | "
        f"{result.wall_s:.1f} s wall"
    )


# ---------------------------------------------------------------------------- CLI
def player_spec(value: str) -> str:
    """An expert's name or ``agent:PATH`` (the path is checked when the match starts)."""
    if value in EXPERT_NAMES or value.startswith(AGENT_PREFIX):
        return value
    raise argparse.ArgumentTypeError(
        f"invalid choice: {value!r} (choose from {', '.join(EXPERT_NAMES)}, or "
        f"{AGENT_PREFIX}PATH)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sides = f"an expert ({', '.join(EXPERT_NAMES)}) or {AGENT_PREFIX}PATH, a kept agent"
    parser.add_argument("--scenario", default=None,
                        help="scenario name or YAML path (default fig9c; with an agent on a "
                             "side, the game it was trained in, from its fixed posture)")
    parser.add_argument("--posture", default=None,
                        help="play from this scenario's initial posture (name or YAML path) "
                             "under the game rules of --scenario or of the agent")
    parser.add_argument("--perturbed", action="store_true",
                        help="move each side's initial state per round by up to "
                             f"{spread_words()}; "
                             "with --agents-report or --runs-report, rows from the perturbed "
                             "postures beside the fixed ones")
    parser.add_argument("--red", default="expert", type=player_spec, metavar="POLICY",
                        help=f"red's policy: {sides} (default expert)")
    parser.add_argument("--blue", default="pursuit", type=player_spec, metavar="POLICY",
                        help=f"blue's policy: {sides} (default pursuit)")
    parser.add_argument("--rounds", type=int, default=100, help="rounds played (default 100)")
    parser.add_argument("--seed", type=int, default=0, help="round i is seeded seed + i")
    parser.add_argument("--weapon-zone", default=None,
                        help="weapon-zone variant to use instead of the scenario's active one")
    parser.add_argument("--backend", default="numba", choices=("numba", "python"))
    parser.add_argument("--acmi", default=None, help="write one round as a Tacview ACMI file")
    parser.add_argument("--acmi-round", type=int, default=0, help="which round --acmi writes")
    parser.add_argument("--acmi-rate", type=float, default=10.0,
                        help="frames per second --acmi writes (default 10; 1 = one per decision)")
    parser.add_argument("--trace", default=None, metavar="CSV",
                        help="write one round decision by decision (manoeuvres, range, angles, "
                             "both aircraft's states, health, red's reward terms) as CSV")
    parser.add_argument("--trace-round", type=int, default=0,
                        help="which round --trace writes")
    parser.add_argument("--json", default=None,
                        help="also write the summary as JSON to this path ('-' for stdout)")
    parser.add_argument("--report", default=None,
                        help="play the experts report's match-ups and write it (Markdown) here")
    parser.add_argument("--agents-report", default=None, metavar="PATH",
                        help="play every kept agent under --agents from each posture against "
                             f"{', '.join(AGENT_OPPONENTS)} and write the table (Markdown) here")
    parser.add_argument("--agents", default="reports/agents", metavar="DIR",
                        help="kept agents for --agents-report (default reports/agents)")
    parser.add_argument("--runs-report", default=None, metavar="PATH",
                        help="play the final checkpoints of every finished run of --groups "
                             "from each posture against straight, random and expert, and "
                             "write the table (Markdown, 95 %% intervals over seeds) here")
    parser.add_argument("--runs", default="runs", metavar="DIR",
                        help="runs root for --runs-report (default runs)")
    parser.add_argument("--groups", nargs="+", default=None, metavar="GROUP",
                        help="run groups for --runs-report: directories under --runs "
                             "(fig11, ablations.combined, ...)")
    parser.add_argument("--act-with", choices=ACTING_NETWORKS, default=None,
                        help="for --runs-report: the Q-network each checkpoint acts with, "
                             "the online one (as SB3 predicts) or its target network (SB3's "
                             "Polyak average of it), with a table of its change against the "
                             "online one (default: the one each run's evaluation acts with, "
                             "evaluation.network)")


def _write_report(flag: str, path: str, build: Callable[[], str]) -> int:
    """Build a report and write it to ``path``; a missing input is one line naming ``flag``."""
    try:
        text = build()
    except (FileNotFoundError, ValueError) as error:
        print(f"bench play: {flag}: {error}", file=sys.stderr)
        return 2
    write_atomic(path, text)
    print(f"wrote {path}")
    return 0


def _one_torch_thread() -> None:
    """Agents act on one observation at a time, where torch's extra threads only contend
    with whatever else runs (training beside a report); training's evaluation plays on one
    thread too."""
    import torch

    torch.set_num_threads(1)


def run(args: argparse.Namespace) -> int:
    if args.rounds < 1:
        print(f"bench play: --rounds must be >= 1, got {args.rounds}", file=sys.stderr)
        return 2
    if args.seed < 0:
        print(f"bench play: --seed must be >= 0, got {args.seed}", file=sys.stderr)
        return 2
    if args.report:
        text = build_report(args.rounds, args.seed)
        write_atomic(args.report, text)
        print(f"wrote {args.report}")
        return 0
    if args.agents_report:
        _one_torch_thread()
        return _write_report("--agents-report", args.agents_report,
                             lambda: build_agent_postures_report(args.agents, args.rounds,
                                                                 args.seed,
                                                                 with_perturbed=args.perturbed))
    if args.runs_report:
        if not args.groups:
            print("bench play: --runs-report needs --groups (directories under --runs)",
                  file=sys.stderr)
            return 2
        _one_torch_thread()
        command = (f"bench play --runs-report {args.runs_report} --runs {args.runs} --groups "
                   f"{' '.join(args.groups)} --rounds {args.rounds} --seed {args.seed}"
                   + " --perturbed" * args.perturbed
                   + (f" --act-with {args.act_with}" if args.act_with else ""))
        return _write_report("--runs-report", args.runs_report,
                             lambda: build_runs_postures_report(args.runs, args.groups, command,
                                                                args.rounds, args.seed,
                                                                with_perturbed=args.perturbed,
                                                                network=args.act_with))
    for flag, wanted, value in (("--acmi-round", args.acmi, args.acmi_round),
                                ("--trace-round", args.trace, args.trace_round)):
        if wanted and not 0 <= value < args.rounds:
            print(f"bench play: {flag} must be in 0..{args.rounds - 1}, got {value}",
                  file=sys.stderr)
            return 2
    aircraft = None
    agents = [(flag, spec) for flag, spec in (("--red", args.red), ("--blue", args.blue))
              if is_agent(spec)]
    if agents:
        _one_torch_thread()
    try:
        if args.scenario is None and agents:
            flag, spec = agents[0]
            try:
                scenario, aircraft = agent_game(spec)
            except ValueError as error:  # AgentError: the agent named cannot be loaded
                print(f"bench play: {flag}: {error}", file=sys.stderr)
                return 2
            if args.weapon_zone is not None:
                scenario = apply_overrides(scenario, {"weapon_zone.active": args.weapon_zone})
        else:
            scenario = resolve_scenario(args.scenario or "fig9c", args.weapon_zone)
        if args.posture is not None:
            scenario = with_posture(scenario, args.posture)
        if args.perturbed:
            scenario = perturbed(scenario)
    except ScenarioError as error:
        print(f"bench play: {error}", file=sys.stderr)
        return 2
    if args.acmi:

        timing = scenario.timing
        try:
            steps_per_frame(args.acmi_rate, timing.physics_dt_s, timing.physics_steps_per_decision)
        except ValueError as error:
            print(f"bench play: --acmi-rate: {error}", file=sys.stderr)
            return 2
    players = []
    for side, flag, spec in ((RED, "--red", args.red), (BLUE, "--blue", args.blue)):
        if not is_agent(spec):
            players.append(spec)
            continue
        try:
            players.append(make_player(spec, args.rounds, args.seed, side, scenario, aircraft))
        except ValueError as error:  # AgentError: a bad path; else another game's agent
            print(f"bench play: {flag}: {error}", file=sys.stderr)
            return 2
    result = play_match(
        scenario, players[RED], players[BLUE], args.rounds, args.seed,
        record_round=args.acmi_round if args.acmi else None, backend=args.backend,
        record_rate_hz=args.acmi_rate, aircraft=aircraft,
        trace_round=args.trace_round if args.trace else None,
    )
    if args.json == "-":
        print(json.dumps(result.summary(), indent=2))
    else:
        render_match(result)
        if args.json:
            write_atomic(args.json, json.dumps(result.summary(), indent=2) + "\n")
    if args.acmi:

        path = write_acmi(
            args.acmi, result.record,
            title=f"{result.scenario} round {args.acmi_round}: red {result.red} vs blue "
                  f"{result.blue}",
        )
        print(f"wrote {path}", file=sys.stderr if args.json == "-" else sys.stdout)
    if args.trace:
        assert result.trace is not None
        path = write_trace(args.trace, result.trace)
        print(f"wrote {path}", file=sys.stderr if args.json == "-" else sys.stdout)
    return 0
