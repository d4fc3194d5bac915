"""REPORT.md (``bench report``): figures, tables and the claims from stored runs.

``build_report(runs_root, out)`` reads every run under ``runs_root`` (:mod:`.results`),
draws Figs. 10 and 11 (:mod:`.figures`), writes the tables (:mod:`.tables`), asks
:func:`.trajectories.write_fig12` for Fig. 12 and puts it all in ``<out>/REPORT.md`` beside
the paper's claims
(``benchmark.experiments.configs.load_paper_results``). An experiment without finished runs is
reported as missing. Every file is written atomically.
"""

from __future__ import annotations

import importlib
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from benchmark.experiments.configs import ConfigError, list_experiments, load_experiment
from benchmark.experiments.planning import unfinished_runs
from benchmark.experiments.runs import RunPaths
from benchmark.reporting import stats
from benchmark.reporting.ablations import build_ablation_report, run_scores
from benchmark.reporting.figures import plot_fig10, plot_fig11_overlay, plot_fig11_panel
from benchmark.reporting.findings import SECTION_KEY as FINDINGS_KEY
from benchmark.reporting.findings import findings_section
from benchmark.reporting.kept_agents import keep_agents
from benchmark.reporting.paper_profile import SECTION_KEY, paper_profile_body
from benchmark.reporting.readings import reading_line, readings_section, report_reading
from benchmark.reporting.report_file import marked_section, update_section
from benchmark.reporting.results import (
    ALGOS,
    Results,
    display_name,
    load_results,
    runs_roots,
)
from benchmark.reporting.tables import (
    aggregate_table,
    convergence_table,
    fig10_scenarios,
    probability_of_improvement_table,
    to_markdown,
    win_rate_table,
    write_table,
)
from envs.files import write_atomic

TITLE = "Reproduction of Figs. 10–12: LSTM-DQN-HER in 3-D air combat"
"""REPORT.md's first heading."""
FIG11_FILES: dict[str, str] = {algo: f"fig11{letter}.png" for algo, letter in zip(
    ALGOS, "abcde", strict=True)}
AGREEMENT_RULE = ('"agrees" is "yes" when the paper\'s value lies inside our 95 % bootstrap '
                  'confidence interval over seeds (bounds included, up to float rounding), '
                  '"no" otherwise, and "n/a" when we have no value.')


def _field(obj: Any, name: str, default: Any = None) -> Any:
    """``obj.name`` or ``obj[name]``: the paper's results as a model or a plain mapping."""
    if isinstance(obj, Mapping):
        return obj.get(name, default)
    return getattr(obj, name, default)


def _scenario_key(name: str) -> str:
    """``9a`` / ``fig9a`` -> ``fig9a``."""
    return name if name.startswith("fig") else f"fig{name}"


def _load_paper() -> tuple[Any | None, str | None]:
    try:
        module = importlib.import_module("benchmark.experiments.configs")
        return module.load_paper_results(), None
    except (ImportError, AttributeError, OSError) as error:
        return None, f"the paper's values could not be loaded ({type(error).__name__}: {error})"


def _percent(value: float) -> str:
    return "–" if value is None or math.isnan(value) else f"{100.0 * value:.1f} %"


def _number(value: float) -> str:
    return "–" if value is None or math.isnan(value) else f"{value:.1f}"


def _agrees(paper: float, low: float, high: float) -> str:
    if any(v is None or math.isnan(v) for v in (low, high)):
        return "n/a"
    slack = 1e-9 * max(1.0, abs(paper))  # float rounding only (a mean of equal values)
    return "yes" if low - slack <= paper <= high + slack else "no"


def claims_table(paper: Any, wins: pd.DataFrame, convergence: pd.DataFrame) -> pd.DataFrame:
    """The paper's claims beside ours: one row per claim, with the agreement rule applied."""
    rows = []
    sources = _field(paper, "source", {}) or {}

    def add(claim: str, group: str, paper_value: float, ours: pd.DataFrame, percent: bool,
            level: str = "") -> None:
        fmt = _percent if percent else _number
        # "convergence_episode.fig11" first, then its group "convergence_episode".
        source = sources.get(group, sources.get(group.split(".")[0], ""))
        settled = "–"
        if ours.empty:
            mean = low = high = math.nan
            seeds = "0"
        else:
            record = ours.iloc[0]
            mean, low, high = (float(record[k]) for k in ("mean", "ci_low", "ci_high"))
            seeds = str(int(record["n_seeds"]))
            if "n_converged" in record:  # the mean is over the seeds that converged
                seeds = f"{int(record['n_converged'])} of {seeds}"
            if level and "level" in record and not math.isnan(float(record["level"])):
                settled = level.format(float(record["level"]))
        rows.append({"claim": claim, "paper": fmt(float(paper_value)), "ours (mean)": fmt(mean),
                     "95% CI": "–" if math.isnan(low) else f"[{fmt(low)}, {fmt(high)}]",
                     "seeds": seeds, "agrees": _agrees(float(paper_value), low, high),
                     "settles at": settled, "source": source})

    win_rates = _field(paper, "win_rate_vs_expert", {}) or {}
    vs_expert = wins[(wins["experiment"] == "fig11") & (wins["opponent"] == "expert")]
    for algo in _ordered(win_rates):
        add(f"Fig. 11 win rate vs expert, {display_name(algo)}", "win_rate_vs_expert",
            win_rates[algo], vs_expert[vs_expert["algo"] == algo], percent=True)
    episodes = _field(paper, "convergence_episode", {}) or {}
    fig11 = _field(episodes, "fig11", {}) or {}
    ours11 = convergence[convergence["figure"] == "fig11"]
    for algo in _ordered(fig11):
        add(f"Fig. 11 convergence episode, {display_name(algo)}", "convergence_episode.fig11",
            fig11[algo], ours11[ours11["algo"] == algo], percent=False,
            level="{:.1f} wins / 100")
    fig10 = _field(episodes, "fig10", {}) or {}
    ours10 = convergence[convergence["figure"] == "fig10"]
    for scenario in sorted(fig10, key=_scenario_key):
        key = _scenario_key(scenario)
        for algo in _ordered(fig10[scenario]):
            add(f"Fig. 10 convergence episode, {display_name(algo)}, {key[3:]}",
                "convergence_episode.fig10", fig10[scenario][algo],
                ours10[(ours10["scenario"] == key) & (ours10["algo"] == algo)], percent=False,
                level="return {:.3f}")
    return pd.DataFrame(rows, columns=["claim", "paper", "ours (mean)", "95% CI", "seeds",
                                       "agrees", "settles at", "source"])


def _ordered(mapping: Mapping[str, Any]) -> list[str]:
    return sorted(mapping, key=lambda a: ALGOS.index(a) if a in ALGOS else len(ALGOS))


def _manifest_lines(results: Results, roots: list[Path], out: Path,
                    reading: str) -> list[str]:
    manifest = results.manifest
    profile = manifest.get("profile")
    seeds = manifest.get("seeds")
    if profile is None and not results.runs.empty:
        profiles = sorted({str(p) for p in results.runs["profile"].dropna()})
        profile = ", ".join(profiles) or None
    if seeds is None and not results.runs.empty:
        seeds = sorted(int(s) for s in results.runs["seed"].unique())
    seeds_text = " ".join(str(s) for s in seeds) if seeds else "?"
    command = manifest.get("command") or (
        f"bench reproduce fig10 fig11 fig12 --profile {profile or '?'} --seeds {seeds_text}")
    # A root trained under several readings: each invocation's own command line.
    invoked = list(dict.fromkeys(str(item["command"]) for item in manifest.get("invocations", [])
                                 if "--reading" in str(item.get("command", ""))))
    command = "\n".join([command, *invoked])
    machine = manifest.get("machine")
    if isinstance(machine, Mapping):
        machine = ", ".join(f"{k}: {v}" for k, v in machine.items() if v is not None)
    wall = manifest.get("wall_s")
    train_wall = float(results.runs["train_wall_s"].sum()) if not results.runs.empty else 0.0
    lines = [
        "## How to regenerate", "",
        "```", command, f"bench report --runs {' '.join(map(str, roots))} --out {out} "
        f"--reading {reading}", "```",
        "",
        "## Set-up", "",
        f"- profile: {profile or 'not recorded'}",
        f"- seeds: {seeds_text}",
        f"- hardware: {machine or 'not recorded'}",
        f"- wall time of the reproduction: "
        f"{_duration(float(wall)) if wall is not None else 'not recorded'}",
        f"- training wall time, summed over finished runs: {_duration(train_wall)}",
    ]
    for key in ("started_utc", "finished_utc"):
        if manifest.get(key):
            lines.append(f"- {key.replace('_utc', '')}: {manifest[key]} (UTC)")
    lines += ["", _runs_summary(results), ""]
    lines += _missing_lines(results, roots, reading)
    return lines


def _missing_lines(results: Results, roots: Path | Sequence[Path], reading: str) -> list[str]:
    """The runs the manifest's experiments, profile and seeds plan under ``reading`` that
    are not finished under any of ``roots``."""
    roots = runs_roots(roots)
    manifest = results.manifest
    experiments = [e for e in manifest.get("experiments", []) if e in list_experiments()]
    if not experiments or not manifest.get("profile"):
        return []
    try:
        missing = [run for run in unfinished_runs(experiments, manifest["profile"],
                                                  manifest.get("seeds"), roots[0], reading)
                   if not any(RunPaths(root.joinpath(*run.paths.root.parts[-4:])).finished
                              for root in roots[1:])]
    except ConfigError as error:
        return [f"Which runs are missing could not be planned: {error}", ""]
    if not missing:
        return [f"Every run of {', '.join(experiments)} at profile {manifest['profile']} "
                f"is finished.", ""]
    shown = ", ".join("/".join(run.paths.root.parts[-4:]) for run in missing[:20])
    more = f" and {len(missing) - 20} more" if len(missing) > 20 else ""
    return [f"Missing: {len(missing)} run(s) of {', '.join(experiments)} at profile "
            f"{manifest['profile']} are not finished under {_roots_text(roots)} ({shown}{more}); "
            "`bench reproduce` with the command above trains only those.", ""]


def _roots_text(roots: list[Path]) -> str:
    return ", ".join(f"`{root}`" for root in roots)


def _duration(seconds: float) -> str:
    hours, rest = divmod(int(round(seconds)), 3600)
    minutes, secs = divmod(rest, 60)
    return f"{seconds:.0f} s ({hours} h {minutes:02d} min {secs:02d} s)"


def _runs_summary(results: Results) -> str:
    runs = results.runs
    if runs.empty:
        return "No runs were found."
    counts = runs.groupby(["experiment", "scenario"]).agg(
        runs=("seed", "size"), trained=("trained", "sum"), evaluated=("evaluated", "sum"))
    table = to_markdown(counts.reset_index())
    unfinished = runs[~runs["trained"]]
    text = "Runs found (unfinished runs are listed but their data is left out):\n\n" + table
    if not unfinished.empty:
        text += "\nUnfinished (no train_done.json): " + ", ".join(
            f"{r.experiment}/{r.algo}/{r.scenario}/seed_{r.seed}"
            for r in unfinished.itertuples()) + "\n"
    return text


def _link(path: Any, out: Path) -> str:
    """``path`` as a link relative to REPORT.md (absolute, cwd-relative or out-relative)."""
    target = Path(str(path))
    if not target.is_absolute() and not (out / target).exists() and target.exists():
        target = target.resolve()
    if target.is_absolute():
        try:
            return Path(os.path.relpath(target, out.resolve())).as_posix()
        except ValueError:
            return target.as_posix()
    return target.as_posix()


def _fig12(roots: Sequence[Path], out: Path, results: Results, reading: str) -> list[str]:
    lines = ["### Fig. 12: trajectories of LSTM-DQN-HER (9a, 9b)", ""]
    her = results.runs[(results.runs["experiment"] == "fig10")
                       & (results.runs["algo"] == "lstm_dqn_her") & results.runs["trained"]]
    if her.empty:
        return lines + ["Missing: no finished fig10 LSTM-DQN-HER runs to fly.", ""]
    try:
        write_fig12 = importlib.import_module("benchmark.reporting.trajectories").write_fig12
    except (ImportError, AttributeError) as error:
        return lines + [f"Not generated: {type(error).__name__}: {error}", ""]
    entries = write_fig12(roots, out, reading)
    if not entries:
        return lines + ["Missing: no trajectory was written.", ""]
    for entry in entries:
        figure = _link(entry["figure"], out)
        lines.append(f"![Fig. 12 {entry['scenario']}]({figure})")
        lines.append("")
    rows = pd.DataFrame([{
        "scenario": e["scenario"], "run": _relative(e["run"], roots),
        "checkpoint": Path(str(e["checkpoint"])).stem,
        "outcome": e["outcome"], "duration_s": float(e.get("duration_s") or math.nan),
        "wins_vs_expert": e["wins_vs_expert"],
        "figure": f"[png]({_link(e['figure'], out)})", "acmi": f"[acmi]({_link(e['acmi'], out)})",
    } for e in entries])
    return lines + [to_markdown(rows, digits=1)]


def _relative(path: Any, roots: Sequence[Path]) -> str:
    """``path`` below the first of ``roots`` that holds it (a run as
    ``fig10/lstm_dqn_her/fig9a/seed_0``), else as it is."""
    for root in roots:
        try:
            return Path(str(path)).resolve().relative_to(root.resolve()).as_posix()
        except ValueError:
            continue
    return str(path)


def _figure_line(path: Path | None, out: Path, caption: str, missing: str) -> list[str]:
    if path is None:
        return [f"Missing: {missing}", ""]
    return [f"![{caption}]({_link(path.resolve(), out)})", ""]


def build_report(runs_root: Path | str | Sequence[Path | str], out: Path | str, *,
                 paper: Any | None = None, paper_runs: Path | str | None = None,
                 reading: str | None = None) -> Path:
    """Write figures/, tables/ and REPORT.md under ``out``; returns REPORT.md's path.

    ``runs_root``: one runs root or several (runs trained here and results committed from
    elsewhere, :func:`.results.load_results`); Fig. 12's trajectories replay the best
    checkpoint whose model is on disk in any of them. ``paper`` replaces
    ``benchmark.experiments.configs.load_paper_results()`` when given. ``paper_runs``
    (default ``<out>/paper_runs``) holds the committed runs of the paper profile, which
    REPORT.md counts in a section of their own (:mod:`.paper_profile`). The figures and
    tables show one reading's runs (``reading``, default :func:`.readings.report_reading`);
    a section puts every stored reading's win rates side by side.
    """
    roots, out = runs_roots(runs_root), Path(out)
    figures, tables = out / "figures", out / "tables"
    everything = load_results(roots)
    reading = report_reading(everything, reading)
    results = load_results(roots, reading=reading)
    paper_note = None
    if paper is None:
        paper, paper_note = _load_paper()

    wins = win_rate_table(results)
    convergence = convergence_table(results)
    improvement = probability_of_improvement_table(results)
    aggregate = aggregate_table(results)
    for frame, name in ((wins, "win_rates"), (convergence, "convergence"),
                        (improvement, "probability_of_improvement"),
                        (aggregate, "aggregate_iqm")):
        write_table(frame, tables, name)

    lines = [f"# {TITLE}", "",
             "Figures, tables and the comparison below are computed from the stored runs "
             f"under {_roots_text(roots)} by `bench report`; nothing here is retrained.", "",
             reading_line(reading), ""]
    lines += _manifest_lines(results, roots, out, reading)
    paper_root = _paper_root(out, paper_runs)
    lines += [marked_section(SECTION_KEY, paper_profile_body(paper_root, paper_root.as_posix())),
              ""]

    lines += ["## The paper's claims beside ours", "", AGREEMENT_RULE, "",
              "Win rates are the final win rate (mean over the last "
              f"{stats.FINAL_WINDOW:.0%} of the checkpoints) per seed; convergence "
              "episodes follow the definition at the end of this report, and \"settles at\" "
              "is the level L the series converge to (mean over seeds): a curve that stays "
              "flat converges at once, whatever its level.", ""]
    if paper is None:
        lines += [f"Not compared: {paper_note}.", ""]
    else:
        lines += [to_markdown(claims_table(paper, wins, convergence)), ""]
        if _field(paper, "hardware"):
            lines += [f"The paper's hardware: {_field(paper, 'hardware')}.", ""]

    lines += ["## Figures", ""]
    for index, scenario in enumerate(fig10_scenarios()):
        path = plot_fig10(results, scenario, figures / f"fig10{chr(ord('a') + index)}.png")
        lines += [f"### Fig. 10, {scenario[3:]}", ""]
        lines += _figure_line(path, out, f"Fig. 10 {scenario}",
                              f"no finished fig10 runs from {scenario}.")
    lines += ["### Fig. 11 (trained from 9c)", ""]
    for algo in ALGOS:
        path = plot_fig11_panel(results, algo, figures / FIG11_FILES[algo])
        lines += _figure_line(path, out, f"Fig. 11 {display_name(algo)}",
                              f"no evaluated fig11 runs of {display_name(algo)}.")
    path = plot_fig11_overlay(results, figures / "fig11_overlay.png")
    lines += _figure_line(path, out, "Fig. 11 overlay", "no evaluated fig11 runs.")
    ablation_scores = run_scores(everything, "ablations")
    lines += [marked_section(FINDINGS_KEY, findings_section(ablation_scores)), ""]
    lines += _fig12(roots, out, results, reading)

    lines += ["## Tables", "", "### Final win rates (fraction of rounds won)", "",
              "[CSV](tables/win_rates.csv)", "", _or_missing(wins),
              "### Aggregate over opponents (interquartile mean)", "",
              "Every (opponent, seed) final win rate of an algorithm pooled, as rliable "
              "aggregates tasks x runs: IQM with a stratified bootstrap 95 % CI (seeds "
              "resampled within each opponent), and the plain mean.", "",
              "[CSV](tables/aggregate_iqm.csv)", "", _or_missing(aggregate),
              "### Convergence episodes", "", "[CSV](tables/convergence.csv)", "",
              _or_missing(convergence),
              "### Probability of improvement (Fig. 11, final win rate vs expert)", "",
              "P(row > column) + 0.5 P(row = column) over all pairs of seeds "
              "(Agarwal et al., 2021), 95 % bootstrap CI.", "",
              "[CSV](tables/probability_of_improvement.csv)", "", _or_missing(improvement)]
    lines += readings_section(roots, everything, reading, tables)
    kept = keep_agents(everything, out / "agents")
    if not kept.empty:
        lines += ["## Kept agents", "", f"The best checkpoint of each experiment and "
                  f"algorithm ({len(kept)}), loadable and playable: "
                  "[agents/README.md](agents/README.md).", ""]
    ablations = build_ablation_report(everything, out, scores=ablation_scores)
    if ablations is not None:
        lines += ["## Ablations", "", f"Every variant of `ablations.yaml`, side by side: "
                  f"[{ablations.name}]({ablations.name}).", ""]
    lines += ["## Definitions", "",
              f"- Convergence episode: let L be the mean of the last {stats.CONVERGENCE_TAIL:.0%} "
              "of a seed's series and R its range (max − min); the convergence episode is the "
              f"first episode from which every value stays within {stats.CONVERGENCE_BAND} R "
              "of L (a flat or one-point series: its first episode; a series whose last value "
              "is outside the band: not converged, left out of the mean). Fig. 10: normalised "
              f"return, trailing mean over {stats.FIG10_SMOOTHING_FRACTION:.0%} of the episodes "
              "every seed reached. Fig. 11: wins vs expert per checkpoint, trailing mean over "
              f"{stats.FIG11_SMOOTHING_FRACTION:.0%} of the checkpoints, indexed by the "
              "training episodes finished at each checkpoint.",
              f"- Final win rate of a seed: mean win fraction over its last "
              f"{stats.FINAL_WINDOW:.0%} of checkpoints (at least one).",
              f"- Confidence intervals: percentile bootstrap over seeds, "
              f"{stats.N_RESAMPLES} resamples, seeded; with one seed (or identical seeds) "
              "the interval is the single value. IQM: 25 %-trimmed mean of the pooled "
              "(opponent, seed) scores.", ""]
    return write_atomic(out / "REPORT.md", "\n".join(lines))


def build_ablations(runs_root: Path | str | Sequence[Path | str],
                    out: Path | str) -> Path | None:
    """``ablations.md``, the kept agents of the ablations' runs and, when REPORT.md exists,
    its section on the rounds' findings alone (the rest of it is left as it is); None when
    no variant run is stored."""
    results = load_results(runs_root)
    scores = run_scores(results, "ablations")
    path = build_ablation_report(results, out, scores=scores)
    if path is None:
        return None
    experiment = load_experiment("ablations")
    kept = experiment.keep_agents or list(experiment.variants)
    mine = results.evaluations["experiment"].isin([f"ablations.{v}" for v in kept])
    keep_agents(Results(results.runs, results.episodes, results.evaluations[mine],
                        results.manifest), Path(out) / "agents")
    report = Path(out) / "REPORT.md"
    if report.is_file():
        update_section(report, FINDINGS_KEY, findings_section(scores), title=TITLE)
    return path


def build_paper_profile(out: Path | str, paper_runs: Path | str | None = None) -> Path:
    """Rewrite only ``<out>/REPORT.md``'s section on the paper profile's committed runs
    (``paper_runs``, default ``<out>/paper_runs``), leaving the rest of REPORT.md as it is:
    a shard committed on a machine without the other runs still updates the count."""
    out = Path(out)
    root = _paper_root(out, paper_runs)
    return update_section(out / "REPORT.md", SECTION_KEY,
                          paper_profile_body(root, root.as_posix()), title=TITLE)


def _paper_root(out: Path, paper_runs: Path | str | None) -> Path:
    """Where the paper profile's committed runs are: ``paper_runs``, else ``<out>/paper_runs``."""
    return Path(paper_runs) if paper_runs is not None else out / "paper_runs"


def _or_missing(frame: pd.DataFrame) -> str:
    return (to_markdown(frame) if not frame.empty else "Missing: no data.\n") + "\n"


__all__ = ["build_ablations", "build_paper_profile", "build_report", "claims_table"]
