# Budgets of `bench reproduce --profile NAME`. A profile scales how long each run trains,
# how many seeds run and how many rounds each checkpoint plays; it never changes an
# algorithm (those are in hyperparams.yaml). `timesteps: null` keeps the experiment's own.

smoke:
  description: every stage of the pipeline, for CI (about 5 minutes on 2 cores)
  timesteps: 2000               # learning starts at 1000: one checkpoint before, one after
  seeds: [0]
  evaluation_rounds: 100
quick:
  description: enough decisions for the curves to move (at most 60 minutes on 2 cores)
  timesteps: 20000
  seeds: [0, 1, 2]
  evaluation_rounds: 100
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
