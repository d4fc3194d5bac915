"""``bench train``: one run of one algorithm from one posture, optionally evaluated."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import torch as th
from rich.console import Console
from rich.progress import Progress as RichProgress

from benchmark.commands.console import print_error
from benchmark.experiments.configs import (
    ALGORITHM_ORDER,
    ConfigError,
    load_hyperparams,
    load_profile,
    parse_overrides,
    resolve_run,
)
from benchmark.experiments.evaluation import evaluate_run
from benchmark.experiments.params_file import load_params_file
from benchmark.experiments.runs import RunPaths
from benchmark.experiments.training import (
    check_stored_config,
    summarise_episodes,
    train_run,
    training_experiment,
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("algo", choices=ALGORITHM_ORDER, help="algorithm to train")
    parser.add_argument("--scenario", default="fig9c", help="starting posture (default fig9c)")
    parser.add_argument("--seed", type=int, default=0, help="run seed (default 0)")
    parser.add_argument("--profile", default="quick",
                        help="budget profile of paper_configs/profiles.yaml (default quick)")
    parser.add_argument("--experiment", default=None,
                        help="experiment config (default: the one that lists the scenario: "
                             "fig10 for fig9a/fig9b, fig11 for fig9c)")
    parser.add_argument("--variant", default=None,
                        help="one of the experiment's variants (ablations.yaml): its "
                             "overrides, under --set")
    parser.add_argument("--reading", default=None, metavar="NAME",
                        help="reading of paper_configs/readings.yaml (paper: the "
                             "paper-literal one); default: the experiment's own")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE",
                        help="override a hyperparameter or a run key (timesteps, minimax, "
                             "evaluation.rounds, ...); repeatable")
    parser.add_argument("--params", type=Path, default=None, metavar="FILE",
                        help="tuned values of this algorithm (bench tune --best); --set wins")
    parser.add_argument("--runs", type=Path, default=Path("runs"),
                        help="root of the run directories (default runs/)")
    parser.add_argument("--evaluate", action="store_true",
                        help="also evaluate every checkpoint when training ends")


def resolve_from_args(args: argparse.Namespace) -> tuple[dict[str, Any], RunPaths]:
    """The run config and directory that ``bench train`` arguments describe."""

    experiment = training_experiment(args.experiment, args.scenario)
    overrides = parse_overrides(args.overrides)
    if args.params is not None:

        tuned = load_params_file(args.params)
        if tuned.algo != args.algo:
            raise ConfigError(f"--params {args.params}: field 'algo': the file is for "
                              f"{tuned.algo!r}, not {args.algo!r}")
        overrides = {**tuned.params, **overrides}
    config = resolve_run(experiment, args.algo, args.scenario, args.seed, args.profile,
                         load_profile(args.profile), load_hyperparams(), overrides,
                         getattr(args, "variant", None), getattr(args, "reading", None))
    return config, RunPaths.of_config(args.runs, config)


def run(args: argparse.Namespace) -> int:
    console = Console()
    try:
        config, paths = resolve_from_args(args)
        check_stored_config(config, paths)
    except ConfigError as error:
        print_error(console, error)
        return 2
    th.set_num_threads(1)
    with RichProgress(console=console, transient=True) as bar:
        task = bar.add_task(f"{config.algo} {config.scenario} seed {config.seed}",
                            total=config.timesteps)
        done = train_run(config, paths, lambda n, total: bar.update(task, completed=n))
    console.print(f"{paths.root}: {done['timesteps']} steps in {done['wall_s']:.0f} s; "
                  f"{summarise_episodes(paths)}", highlight=False)
    if args.evaluate:

        evaluate_run(paths)
        console.print(f"evaluated {len(paths.checkpoints())} checkpoints into {paths.eval_dir}")
    return 0
