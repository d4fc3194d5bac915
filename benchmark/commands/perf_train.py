"""``bench perf train``: training and evaluation cost, one env against several, and the
paper profile projected for both."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import pandas as pd
import torch

from benchmark.experiments.configs import ALGORITHM_ORDER, ConfigError
from benchmark.experiments.machine import cpu_model
from benchmark.perf.reproduce import frame_markdown
from benchmark.perf.training import measure, ordered, projections
from benchmark.reporting.report_file import update_section

SECTION = "bench perf train"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--algorithms", nargs="+", default=None, choices=ALGORITHM_ORDER,
                        metavar="ALGO", help="default: all five")
    parser.add_argument("--decisions", type=int, default=8000,
                        help="decisions per feed-forward run (default 8000)")
    parser.add_argument("--recurrent-decisions", type=int, default=16000,
                        help="decisions per recurrent run (default 16000: ten gradient steps "
                             "at 8 envs)")
    parser.add_argument("--n-envs", type=int, default=8, help="the new setting (default 8)")
    parser.add_argument("--variant", default="combined_postures_easy_first",
                        help="the ablation variant trained (default "
                             "combined_postures_easy_first)")
    parser.add_argument("--rounds", type=int, default=100,
                        help="evaluation rounds against the expert (default 100)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=1,
                        help="torch CPU threads (default 1, as every run of bench reproduce)")
    parser.add_argument("--markdown", type=Path, default=None,
                        help="write the section into this report (e.g. reports/perf.md)")


def section(args: argparse.Namespace, measured: pd.DataFrame, projected: pd.DataFrame) -> str:
    command = "bench perf train " + " ".join(sys.argv[3:]) if len(sys.argv) > 3 else (
        "bench perf train")
    speedups = []
    for algo, group in measured.groupby("algo", sort=False):
        old, new = group.iloc[0], group.iloc[-1]
        evaluation = (group["eval_s_autoreset"] / group["eval_s_once"]).to_list()
        speedups.append({
            "algo": algo,
            "training": f"{old['train_ms_per_decision'] / new['train_ms_per_decision']:.2f}x",
            "evaluation (each model)": ", ".join(f"{ratio:.2f}x" for ratio in evaluation)})
    old = projected["n_envs"] == 1
    old_total, new_total = projected[old]["core_h"].sum(), projected[~old]["core_h"].sum()
    lines = [
        "## Training and evaluation, old settings against new (`bench perf train`)", "",
        f"- command: `{command}`",
        f"- machine: {cpu_model()}, {os.cpu_count()} logical CPUs, torch {torch.__version__}, "
        f"{torch.get_num_threads()} torch thread(s); load average at the end "
        + ", ".join(f"{load:.2f}" for load in os.getloadavg()),
        f"- reading: ablations variant `{args.variant}`, fig9c, seed {args.seed}; each "
        "algorithm trained with one env and then with "
        f"{args.n_envs}, back to back in one process; the last model plays {args.rounds} "
        "rounds against the expert both ways (the records are checked equal)", "",
        "Measured (milliseconds per decision; seconds per checkpoint and opponent):", "",
        frame_markdown(measured[["algo", "setting", "decisions", "train_ms_per_decision",
                                 "gradient_ms_per_decision", "other_ms_per_decision",
                                 "eval_s_autoreset", "eval_s_once"]]), "",
        "Same-run ratios (old / new; training: one env against several, evaluation: the "
        "same model with autoreset against each round once):", "",
        frame_markdown(pd.DataFrame(speedups)), "",
        "Projected `paper` profile on this machine from these costs (figs 10 and 11, "
        "300 checkpoints a run; evaluation at both models' mean cost, the old way and the "
        "new; short-trained agents' rounds end early, so the evaluation part is a lower "
        "bound):", "",
        frame_markdown(projected[["algo", "setting", "runs", "train_ms_per_decision",
                                  "train_core_h", "eval_core_h", "core_h"]]), "",
        f"Total: {old_total:.1f} core-hours with the old settings, {new_total:.1f} with the "
        f"new ({old_total / new_total:.1f}x).",
    ]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    for name in ("decisions", "recurrent_decisions", "n_envs", "rounds", "threads"):
        if getattr(args, name) < 1:
            print(f"bench perf train: --{name.replace('_', '-')} must be >= 1", file=sys.stderr)
            return 2
    torch.set_num_threads(args.threads)
    try:
        measured = measure(ordered(args.algorithms), args.decisions, args.recurrent_decisions,
                           args.n_envs, args.variant, args.rounds, args.seed)
    except ConfigError as error:
        print(f"bench perf train: {error}", file=sys.stderr)
        return 2
    text = section(args, measured, projections(measured))
    print(text)
    if args.markdown is not None:
        update_section(args.markdown, SECTION, text, "Performance")
    return 0
