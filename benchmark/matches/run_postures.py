"""Finished runs from every posture (``bench play --runs-report``): each seed's last
checkpoints, in the game the run learned, from each of the paper's initial postures
against the trivial opponents and the expert, with 95 % intervals over seeds.

The ablation table scores runs from their training scenario's posture only; an issue's
bar such as ">= 90 % against `straight` from each of fig9a/b/c" needs the others too. A
run's score is the mean over the same final window of checkpoints the ablation table uses
(``FINAL_WINDOW``), since consecutive checkpoints of one run can differ by the whole
range. Round ``i`` of every match is seeded ``seed + i``.

Each checkpoint's scores are kept in its run directory (``postures/step_N.json``, one entry
per posture row, opponent, rounds and seed), so a report killed half-way resumes, and one
over more seeds plays only the new runs. Delete those files after changing the game's code,
as a run's ``eval/`` would be.
"""

from __future__ import annotations

import datetime as dt
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from benchmark.experiments.configs import PAPER_READING
from benchmark.experiments.export import finished_runs
from benchmark.experiments.runs import RunPaths, load_model, read_json, write_json_atomic
from benchmark.matches.agent_postures import play_agent, postures_words, report_postures
from benchmark.matches.agents import Agent, trained_game
from benchmark.matches.play import POSTURES, posture_label, spread_words
from benchmark.reporting.ablations import percent_interval, t_interval
from benchmark.reporting.report_file import markdown_table
from benchmark.reporting.stats import FINAL_WINDOW, final_window
from envs.layout import RED

RUN_OPPONENTS: tuple[str, ...] = ("straight", "random", "expert")


def run_agent(run: RunPaths, timesteps: int, network: str | None = None) -> Agent:
    """The checkpoint at ``timesteps`` of a run directory as an :class:`Agent`, acting with
    its ``network`` (``ACTING_NETWORKS``; None: the one its evaluation acts with)."""
    config = run.load_config()
    network = network or config.evaluation.acting_network
    model = load_model(run, run.checkpoint(timesteps), device="cpu", network=network)
    info = {"seed": config.seed, "timesteps": timesteps, "run": str(run.root),
            "network": network}
    return Agent(run.root, config, model, info, trained_game(config))


def final_checkpoints(run: RunPaths) -> list[int]:
    """The timesteps of the run's final window of checkpoints still on disk."""
    steps = [timesteps for timesteps, _ in run.checkpoints()]
    return steps[-final_window(len(steps)):] if steps else []


def match_key(posture: str, moved: bool, opponent: str, rounds: int, seed: int,
              network: str = "online") -> str:
    """What a kept score was played with; a perturbed row names its spread, a checkpoint
    acting with its target network says so (the online one, as scores kept before the
    choice existed, does not)."""
    start = f"perturbed by up to {spread_words()}" if moved else "fixed"
    acting = "" if network == "online" else f", {network} network"
    return f"{posture}, {start}, vs {opponent}, {rounds} rounds seeded {seed}{acting}"


def score_run(run: RunPaths, opponents: tuple[str, ...], rounds: int, seed: int,
              progress: bool = True, with_perturbed: bool = False, network: str | None = None,
              ) -> dict[tuple[str, str], dict[str, float]]:
    """Per (posture row, opponent): the run's win, kill and crash fractions, averaged over
    its final window of checkpoints, acting with ``network`` (None: the one its evaluation
    acts with); a match already kept in the run is not replayed."""
    network = network or run.load_config().evaluation.acting_network
    totals: dict[tuple[str, str], list[list[float]]] = {}
    for timesteps in final_checkpoints(run):
        kept_path = run.root / "postures" / f"step_{timesteps:07d}.json"
        kept: dict[str, list[float]] = read_json(kept_path) if kept_path.is_file() else {}
        agent: Agent | None = None
        for posture, moved in report_postures(with_perturbed):
            label = posture_label(posture, moved)
            for opponent in opponents:
                key = match_key(posture, moved, opponent, rounds, seed, network)
                if key not in kept:
                    agent = agent or run_agent(run, timesteps, network)
                    r = play_agent(agent, posture, opponent, rounds, seed, moved)
                    kept[key] = [r.wins(RED) / rounds, r.kills_by(RED) / rounds,
                                 r.crashes(RED) / rounds]
                    write_json_atomic(kept_path, kept)
                    if progress:
                        print(f"  {run.root} step {timesteps} {label} vs {opponent}: "
                              f"W {r.wins(RED)} ({r.wall_s:.1f} s)", file=sys.stderr, flush=True)
                totals.setdefault((label, opponent), []).append(kept[key])
    return {key: dict(zip(("win", "kill", "crash"), np.mean(values, axis=0), strict=True))
            for key, values in totals.items()}


def build_runs_postures_report(runs_root: Path | str, groups: list[str], command: str,
                               rounds: int = 100, seed: int = 0,
                               opponents: tuple[str, ...] = RUN_OPPONENTS,
                               progress: bool = True, with_perturbed: bool = False,
                               network: str | None = None) -> str:
    """The Markdown of the report: one table per run group and algorithm, every checkpoint
    acting with its ``network`` (``ACTING_NETWORKS``; None: the one its run's evaluation
    acts with). Given a network other than the online one, it adds that network's paired
    change against the online one."""
    started = time.perf_counter()
    runs = finished_runs(runs_root, groups)
    if not runs:
        raise FileNotFoundError(f"no finished run of {', '.join(groups)} under {runs_root}")
    # one table per training scenario too: Fig. 10's runs of an algorithm start from 9a or 9b
    by_group: dict[tuple[str, str, str], list[RunPaths]] = {}
    for run in runs:
        by_group.setdefault(run.root.parts[-4:-1], []).append(run)
    scenarios = Counter((group, algo) for group, algo, _ in by_group)
    lines = [
        "# Finished runs from every posture", "",
        f"Generated by `{command}` on {dt.datetime.now(dt.UTC):%Y-%m-%d %H:%M} UTC. Each "
        f"seed's final {FINAL_WINDOW:.0%} of the checkpoints on disk (the last, for a run "
        "that keeps only its best and last) plays red, greedily"
        + _acting_words(network, runs) + " in the game "
        f"its run learned, from each of the paper's postures ({', '.join(POSTURES)}), "
        f"{rounds} rounds seeded {seed}..{seed + rounds - 1} per opponent; a seed's score is "
        "the mean over those checkpoints, and each cell the mean over seeds with a Student-t "
        "95 % interval. Kills: wins by shooting (the others are the opponent crashing). "
        "Against `straight`, which draws nothing from the seed, a greedy checkpoint's "
        "rounds from one posture mostly end alike, so its score there is near 0 or 100 "
        "(docs/reading.md, what 100 rounds from a fixed posture measure)."
        + postures_words(with_perturbed), "",
    ]
    changes: dict[bool, list[dict[tuple[str, str], float]]] = {}
    for (group, algo, scenario), group_runs in by_group.items():
        scores = [score_run(run, opponents, rounds, seed, progress, with_perturbed, network)
                  for run in group_runs]
        configs = [run.load_config() for run in group_runs]
        if network is not None and network != "online":
            for run, config, score in zip(group_runs, configs, scores, strict=True):
                online = score_run(run, opponents, rounds, seed, progress, with_perturbed,
                                   "online")
                changes.setdefault(config.minimax, []).append(
                    {key: score[key]["win"] - online[key]["win"] for key in score})
        seeds = [config.seed for config in configs]
        reading = configs[0].reading or PAPER_READING
        trained = (f" / trained from {scenario} ({reading} reading)"
                   if scenarios[group, algo] > 1 else "")
        lines += [f"## {group} / {algo}{trained}", "",
                  f"Seeds {', '.join(str(s) for s in seeds)}.", ""]
        header = ["posture", *(f"win % vs {o}" for o in opponents),
                  *(f"kill % vs {o}" for o in opponents), "crash % all"]
        rows: list[list[Any]] = []
        for posture in (posture_label(p, moved) for p, moved in report_postures(with_perturbed)):
            row: list[Any] = [posture]
            for metric in ("win", "kill"):
                row += [percent_interval(*t_interval([s[(posture, o)][metric] for s in scores]))
                        for o in opponents]
            crash = [np.mean([s[(posture, o)]["crash"] for o in opponents]) for s in scores]
            row.append(percent_interval(*t_interval(crash)))
            rows.append(row)
        lines += markdown_table(header, rows)
        lines += [""]
    if changes:
        lines += _network_change_tables(changes, network, opponents, with_perturbed)
    lines += [f"Total wall time {time.perf_counter() - started:.0f} s.", ""]
    return "\n".join(lines)


def _acting_words(network: str | None, runs: list[RunPaths]) -> str:
    """How the report's checkpoints act, for its opening paragraph (nothing: online)."""
    acting = ({network} if network is not None
              else {run.load_config().evaluation.acting_network for run in runs})
    if acting == {"online"}:
        return ""
    if acting == {"target"}:
        return ", acting with its target network (SB3's Polyak average of the online one),"
    return (", acting with the Q-network its run's evaluation acts with (`evaluation.network`:"
            " online or target),")


def _network_change_tables(changes: dict[bool, list[dict[tuple[str, str], float]]],
                           network: str, opponents: tuple[str, ...],
                           with_perturbed: bool) -> list[str]:
    """Win % acting with ``network`` minus win % acting with the online network, the same
    checkpoints, paired per run and pooled over the report's runs, apart for the runs with
    the minimax head (a joint-action game acts differently from one value per action)."""
    lines = [f"## Acting with the {network} network against the online one", "",
             f"Per run, its win % acting with the {network} network minus its win % acting "
             "with the online network (the same checkpoints and rounds), in points; each cell "
             "the mean over the runs with a Student-t 95 % interval.", ""]
    header = ["posture", *(f"Δ win % vs {o}" for o in opponents)]
    for minimax in sorted(changes):
        runs = changes[minimax]
        count = f"{len(runs)} run{'s' * (len(runs) != 1)}"
        lines += [f"### {count} {'with' if minimax else 'without'} the minimax head", ""]
        rows = []
        for posture in (posture_label(p, moved) for p, moved in report_postures(with_perturbed)):
            row: list[Any] = [posture]
            for opponent in opponents:
                mean, low, high = t_interval([run[(posture, opponent)] for run in runs])
                row.append(f"{100 * mean:+.0f}" if low == high else
                           f"{100 * mean:+.0f} [{100 * low:+.0f}, {100 * high:+.0f}]")
            rows.append(row)
        lines += markdown_table(header, rows)
        lines += [""]
    return lines


__all__ = ["RUN_OPPONENTS", "build_runs_postures_report", "final_checkpoints", "match_key",
           "run_agent", "score_run"]
