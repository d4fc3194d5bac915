# Budgets of `bench reproduce --profile NAME`. A profile scales how long each run trains,
# how many seeds run, how many rounds each checkpoint plays and (`checkpoint_every`) how
# often a checkpoint is written; it never changes an algorithm (hyperparams.yaml) or a
# reading (readings.yaml). `timesteps: null` keeps the experiment's own.

smoke:
  description: every stage of the pipeline, for CI (about 5 minutes on 2 cores)
  timesteps: 2000               # learning starts at 1000: one checkpoint before, one after
  seeds: [0]
  evaluation_rounds: 100
quick:
  # Under the default reading its curricula reach the figure's own posture only at 25,000
  # decisions, after this budget: its runs never train from the posture they are scored on.
  description: enough decisions for the curves to move (at most 60 minutes on 2 cores)
  timesteps: 20000
  seeds: [0, 1, 2]
  evaluation_rounds: 100
medium:
  description: >-
    the figures under the default reading at a budget 2 cores reach (about 40 minutes):
    50,000 decisions (its curricula reach the figure's own posture and the mixture of
    opponents at 25,000), a checkpoint every 5,000 decisions
  timesteps: 50000
  seeds: [0, 1, 2]
  evaluation_rounds: 100
  checkpoint_every: 5000
large:
  description: >-
    the figures under the default reading at the experiments' own 300,000 decisions (the
    ablations' budget for the default reading's rows, which Fig. 11's runs then train as),
    a checkpoint every 10,000 decisions, 3 seeds (61 min for the 45 runs on 2 cores)
  timesteps: null
  seeds: [0, 1, 2]
  evaluation_rounds: 100
  checkpoint_every: 10000
  keep_checkpoints: best_and_last
ablation:
  description: the ablations' own budget (50,000 decisions per run), 3 seeds (about 2.5 h on 2 cores)
  timesteps: null
  seeds: [0, 1, 2]
  evaluation_rounds: 100
paper:
  description: the paper's scale, about 1000 episodes of up to 300 decisions per run (docs/reading.md §9)
  timesteps: null
  seeds: [0, 1, 2, 3, 4]        # the paper does not give its number of seeds
  evaluation_rounds: 100
  # 300 checkpoints a run: each is evaluated as it is written and only the best (most wins
  # against the expert) and the last stay on disk (the same numbers as keeping them all).
  keep_checkpoints: best_and_last
