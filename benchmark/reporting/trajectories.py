"""Fig. 12: 3-D trajectories of the best trained LSTM-DQN-HER agent from fig9a and fig9b.

Which runs are drawn is ``paper_configs/experiments/fig12.yaml``'s ``uses`` (Fig. 10's
``lstm_dqn_her`` runs from fig9a and fig9b), one panel per algorithm and scenario in that
order. The agent shown is the evaluated checkpoint with the most wins against the expert
over all seeds of those runs; it plays one deterministic round
(seed 0) in the single env with the round recorder on, and the round is drawn in 3-D
(``figures/fig12a.png``, ``fig12b.png``) and written for Tacview (``acmi/fig12a.acmi``, ...).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the "3d" projection)

from benchmark.experiments.configs import (
    PAPER_READING,
    DerivedExperiment,
    load_experiment,
    reading_label,
)
from benchmark.experiments.evaluation import selection_key
from benchmark.experiments.runs import RunPaths, is_recurrent, load_model, make_env
from benchmark.reporting.results import display_name, runs_roots
from envs.files import write_file_atomic
from envs.layout import H, X, Y
from envs.tacview import RoundRecord, write_acmi

FIG12_EXPERIMENT = "fig12"
SIDE_COLOURS = ("#d01010", "#1030d0")
SIDE_LABELS = ("red (agent)", "blue (opponent)")
SHADOW_COLOUR = "#b0b0b0"
MARKER_PERIOD_S = 10.0


def _seed_of(run: RunPaths) -> int:
    """The run's seed: from config.json when present, else from its ``seed_N`` folder."""
    if run.config.is_file():
        return run.load_config().seed
    name = run.root.name
    return int(name.split("_", 1)[1]) if name.startswith("seed_") else 0


def best_checkpoint(
    runs: Sequence[RunPaths], opponent: str = "expert"
) -> tuple[RunPaths, Path, dict[str, Any]]:
    """The evaluated checkpoint of ``runs`` with the most wins against ``opponent``.

    Ties go to fewer losses, then to more training (later timesteps: the longer-trained of
    two equal agents), then to the lower seed (a fixed, reproducible choice). Only
    evaluations whose checkpoint file still exists count. Raises ``ValueError`` when none.
    """
    best: tuple[tuple[int, int, int, int], RunPaths, Path, dict[str, Any]] | None = None
    for run in runs:
        seed = _seed_of(run)
        for record in run.evaluations():
            ranked = selection_key(record, opponent)
            path = run.checkpoint(int(record["timesteps"]))
            if ranked is None or not path.is_file():
                continue
            key = (*ranked, -seed)
            if best is None or key > best[0]:
                best = (key, run, path, record)
    if best is None:
        raise ValueError(
            f"no evaluated checkpoint against {opponent!r} in "
            f"{', '.join(str(r.root) for r in runs) or 'no runs'}"
        )
    return best[1], best[2], best[3]


def play_recorded_round(
    run: RunPaths, checkpoint: Path | str, opponent: str = "expert", seed: int = 0
) -> tuple[RoundRecord, dict[str, Any]]:
    """One deterministic recorded round and the info of its last step."""
    config = run.load_config()
    model = load_model(run, checkpoint)
    env = make_env(config, opponent, record=True)
    try:
        observation, info = env.reset(seed=int(seed))
        recurrent = is_recurrent(model)
        state: Any = None
        episode_start = np.ones(1, dtype=bool)
        done = False
        while not done:
            if recurrent:
                action, state = model.predict(observation, state=state,
                                              episode_start=episode_start, deterministic=True)
                episode_start = np.zeros(1, dtype=bool)
            else:
                action, _ = model.predict(observation, deterministic=True)
            observation, _, terminated, truncated, info = env.step(int(action))
            done = bool(terminated or truncated)
        return env.unwrapped.round_record(), info
    finally:
        env.close()


def record_round(
    run: RunPaths, checkpoint: Path | str, opponent: str = "expert", seed: int = 0
) -> RoundRecord:
    """One deterministic round of ``checkpoint`` against ``opponent``, as a tacview record."""
    return play_recorded_round(run, checkpoint, opponent, seed)[0]


def _marker_rows(times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows nearest each multiple of ``MARKER_PERIOD_S`` after the start, and those times."""
    marks = np.arange(MARKER_PERIOD_S, times[-1] + 1e-9, MARKER_PERIOD_S)
    rows = np.clip(np.searchsorted(times, marks - 1e-9), 0, len(times) - 1)
    return rows, marks


def plot_round_3d(record: RoundRecord, path: Path | str, title: str) -> Path:
    """Draw ``record`` in 3-D as a PNG at ``path`` (atomic); returns the path.

    Tracks in the sides' colours over east, north, altitude; their ground shadow in light
    grey on the axis floor; a dot every 10 s labelled with its time; a circle at the start,
    a square at the end; hits (x), kills (star) and crashes (triangle) on the target.
    """

    figure = Figure(figsize=(8.0, 6.5), dpi=120)
    FigureCanvasAgg(figure)
    axes = figure.add_subplot(projection="3d")
    states = record.states
    east, north, altitude = states[:, :, Y], states[:, :, X], states[:, :, H]
    span = float(np.ptp(altitude)) or 1000.0
    floor = float(altitude.min()) - 0.1 * span
    rows, marks = _marker_rows(record.times)
    for side in (0, 1):
        colour = SIDE_COLOURS[side]
        e, n, a = east[:, side], north[:, side], altitude[:, side]
        axes.plot(e, n, np.full(len(e), floor), color=SHADOW_COLOUR, lw=1.0)
        axes.plot(e, n, a, color=colour, lw=2.0, label=SIDE_LABELS[side])
        axes.scatter(e[rows], n[rows], a[rows], color=colour, s=10, depthshade=False)
        for row, mark in zip(rows, marks, strict=True):
            axes.text(e[row], n[row], a[row], f" {mark:.0f} s", color=colour, fontsize=6)
        axes.scatter(e[0], n[0], a[0], color=colour, marker="o", s=60, edgecolors="black",
                     depthshade=False)
        axes.scatter(e[-1], n[-1], a[-1], color=colour, marker="s", s=60, edgecolors="black",
                     depthshade=False)
    styles = {"hit": ("x", 50), "kill": ("*", 160), "crash": ("^", 90)}
    seen: set[str] = set()
    for event in record.events:
        row = min(int(np.searchsorted(record.times, event.t - 1e-9)), len(record.times) - 1)
        marker, size = styles[event.kind]
        target = event.target
        axes.scatter(east[row, target], north[row, target], altitude[row, target],
                     color="black", marker=marker, s=size, depthshade=False,
                     label=event.kind if event.kind not in seen else None)
        seen.add(event.kind)
    axes.set_zlim(bottom=floor)
    axes.set_xlabel("east (m)")
    axes.set_ylabel("north (m)")
    axes.set_zlabel("altitude (m)")
    handles, labels = axes.get_legend_handles_labels()
    for marker, label in (("o", "start"), ("s", "end")):
        handles.append(Line2D([], [], marker=marker, color="white", markeredgecolor="black",
                              markersize=7, linestyle="none"))
        labels.append(label)
    handles.append(Line2D([], [], color=SHADOW_COLOUR, lw=1.0))
    labels.append("ground track")
    axes.legend(handles, labels, loc="upper left", fontsize="small")
    axes.set_title(title, fontsize="medium")
    return write_file_atomic(path, lambda tmp: figure.savefig(tmp, format="png"))


def _fig12_runs(runs_root: Path, experiment: str, algo: str, scenario: str) -> list[RunPaths]:
    """The runs of ``experiment``, ``algo`` and ``scenario`` that have evaluation results."""
    base = Path(runs_root) / experiment / algo / scenario
    runs = [RunPaths(p) for p in sorted(base.glob("seed_*")) if p.is_dir()]
    return [r for r in runs if r.config.is_file() and any(r.eval_dir.glob("step_*.json"))]


def fig12_choices(runs_root: Path | str | Sequence[Path | str],
                  reading: str = PAPER_READING) -> list[dict[str, Any]]:
    """What Fig. 12 flies under ``reading``: per panel of ``fig12.yaml``'s ``uses`` that has
    an evaluated checkpoint on disk, ``panel`` (its index), ``algo``, ``scenario``, ``run``,
    ``checkpoint`` and ``evaluation`` (:func:`best_checkpoint` over the runs of every root,
    so a model exported beside results committed elsewhere is found)."""
    roots = runs_roots(runs_root)
    fig12 = load_experiment(FIG12_EXPERIMENT)
    assert isinstance(fig12, DerivedExperiment), "fig12.yaml draws on another experiment's runs"
    source = fig12.uses
    panels = [(algo, scenario) for algo in source.algorithms for scenario in source.scenarios]
    chosen: list[dict[str, Any]] = []
    for index, (algo, scenario) in enumerate(panels):
        label = reading_label(reading, scenario)
        runs = [run for root in roots
                for run in _fig12_runs(root, source.experiment, algo, label)]
        try:
            run, checkpoint, evaluation = best_checkpoint(runs, "expert")
        except ValueError:
            continue
        chosen.append({"panel": index, "algo": algo, "scenario": scenario, "run": run,
                       "checkpoint": checkpoint, "evaluation": evaluation})
    return chosen


def write_fig12(runs_root: Path | str | Sequence[Path | str], out: Path | str,
                reading: str = PAPER_READING) -> list[dict[str, Any]]:
    """Fig. 12a (fig9a) and 12b (fig9b): PNG and ACMI of the best agent's round among the
    runs trained under ``reading`` (readings.yaml) and no other rule, in one runs root or
    several (:func:`fig12_choices`).

    Panels follow ``fig12.yaml``'s ``uses``; a scenario without evaluated runs is skipped
    (nothing returned for it).
    """

    out = Path(out)
    written: list[dict[str, Any]] = []
    for choice in fig12_choices(runs_root, reading):
        figure_name = f"fig12{chr(ord('a') + choice['panel'])}"
        name = display_name(choice["algo"])
        scenario = choice["scenario"]
        run, checkpoint, evaluation = choice["run"], choice["checkpoint"], choice["evaluation"]
        record, info = play_recorded_round(run, checkpoint, "expert", seed=0)
        outcome = str(info["outcome"])
        duration = float(record.times[-1])
        wins = int(evaluation["opponents"]["expert"]["wins"])
        rounds = int(evaluation.get("rounds", 0))
        title = (f"Fig. {figure_name[3:]}: {name} from {scenario} vs expert "
                 f"({checkpoint.stem}, seed {_seed_of(run)}, {wins}/{rounds} wins)\n"
                 f"round seed 0: {outcome} ({info['end_reason']}) after {duration:.1f} s")
        figure = plot_round_3d(record, out / "figures" / f"{figure_name}.png", title)
        acmi = write_acmi(out / "acmi" / f"{figure_name}.acmi", record,
                          title=f"{figure_name}: {name} ({scenario}) vs expert")
        written.append({
            "scenario": scenario,
            "run": str(run.root),
            "checkpoint": str(checkpoint),
            "figure": str(figure),
            "acmi": str(acmi),
            "outcome": outcome,
            "duration_s": duration,
            "wins_vs_expert": wins,
        })
    return written
