# Search spaces of `bench tune ALGO`: one optuna distribution per key, per algorithm.
#
# A key is what `bench train --set KEY=VALUE` takes: a hyperparameter of the algorithm's
# class (hyperparams.yaml), nested with dots (`policy_kwargs.net_arch`), or a run key
# (`timesteps`, `minimax`, ...). Every key is checked against the algorithm when this file
# is loaded. Kinds:
#   float:       {type: float, low: L, high: H, log: false, step: null}
#   int:         {type: int, low: L, high: H, log: false, step: 1}
#   categorical: {type: categorical, choices: [...]}   (choices may be lists, e.g. widths)
#
# The paper tunes nothing it reports (Table 3 gives one value per algorithm), so the
# ranges bracket Table 3's values: the learning rate one decade either side, the discount
# from 0.8 to 0.99 (Table 3: 0.9-0.95), the batch halved or doubled, and the schedule
# values the paper leaves open (hyperparams.yaml, `defaults`) over the ranges common for
# DQN on episodic control tasks.

dqn:
  learning_rate: {type: float, low: 1.0e-4, high: 1.0e-2, log: true}
  gamma: {type: float, low: 0.8, high: 0.99}
  batch_size: {type: categorical, choices: [256, 512, 1024, 2048]}
  tau: {type: float, low: 0.001, high: 0.05, log: true}
  train_freq: {type: categorical, choices: [1, 4, 8, 16]}
  exploration_fraction: {type: float, low: 0.1, high: 0.5}
  exploration_final_eps: {type: float, low: 0.01, high: 0.1, log: true}
  policy_kwargs.net_arch: {type: categorical, choices: [[64, 64], [128, 128], [256, 256]]}

ddqn:
  learning_rate: {type: float, low: 1.0e-4, high: 1.0e-2, log: true}
  gamma: {type: float, low: 0.8, high: 0.99}
  batch_size: {type: categorical, choices: [512, 1024, 2048, 4096]}
  # Hard copies (Table 3: tau None); how often is the open choice.
  target_update_interval: {type: categorical, choices: [250, 500, 1000, 2000]}
  train_freq: {type: categorical, choices: [1, 4, 8, 16]}
  exploration_fraction: {type: float, low: 0.1, high: 0.5}
  exploration_final_eps: {type: float, low: 0.01, high: 0.1, log: true}
  policy_kwargs.net_arch: {type: categorical, choices: [[64, 64], [128, 128], [256, 256]]}

dueling_dqn:
  learning_rate: {type: float, low: 1.0e-4, high: 1.0e-2, log: true}
  gamma: {type: float, low: 0.8, high: 0.99}
  batch_size: {type: categorical, choices: [256, 512, 1024, 2048]}
  tau: {type: float, low: 0.001, high: 0.05, log: true}
  train_freq: {type: categorical, choices: [1, 4, 8, 16]}
  exploration_fraction: {type: float, low: 0.1, high: 0.5}
  exploration_final_eps: {type: float, low: 0.01, high: 0.1, log: true}
  policy_kwargs.net_arch: {type: categorical, choices: [[64, 64], [128, 128], [256, 256]]}

lstm_dqn:
  learning_rate: {type: float, low: 1.0e-4, high: 1.0e-2, log: true}
  gamma: {type: float, low: 0.8, high: 0.99}
  # Sequences per minibatch (Table 3: 512 of 100 decisions).
  batch_size: {type: categorical, choices: [128, 256, 512]}
  sequence_length: {type: categorical, choices: [25, 50, 100]}
  tau: {type: float, low: 0.001, high: 0.05, log: true}
  train_freq: {type: categorical, choices: [50, 100, 200, 400]}
  lstm_hidden_size: {type: categorical, choices: [64, 128, 256]}
  exploration_fraction: {type: float, low: 0.1, high: 0.5}
  exploration_final_eps: {type: float, low: 0.01, high: 0.1, log: true}

lstm_dqn_her:
  learning_rate: {type: float, low: 1.0e-4, high: 1.0e-2, log: true}
  gamma: {type: float, low: 0.8, high: 0.99}
  batch_size: {type: categorical, choices: [128, 256, 512]}
  sequence_length: {type: categorical, choices: [25, 50, 100]}
  tau: {type: float, low: 0.001, high: 0.05, log: true}
  train_freq: {type: categorical, choices: [50, 100, 200, 400]}
  lstm_hidden_size: {type: categorical, choices: [64, 128, 256]}
  exploration_fraction: {type: float, low: 0.1, high: 0.5}
  exploration_final_eps: {type: float, low: 0.01, high: 0.1, log: true}
  # Relabelled goals per stored sequence (docs/reading.md §8 reads k = 4).
  n_sampled_goal: {type: int, low: 1, high: 8}
