# Hyperparameters of the five algorithms: the paper's Table 3, plus what the paper leaves
# open. Every entry of `hyperparams` is a constructor argument of the algorithm's class
# (`algos.build(name, env, minimax=..., **hyperparams)`), checked when this file is loaded.
#
# INTERPRETATION (docs/reading.md §8): Table 3 has lost its row labels. Rows 1-2 alone set
# "Timestep 100" (the LSTM sequence length), so the rows are read in the order
# LSTM-DQN-HER, LSTM-DQN, DQN, DDQN, Dueling DQN. Columns: alpha = learning_rate,
# gamma = gamma, "epsilon-greedy 0.99" = exploration_initial_eps, tau = soft target update
# (None = hard copy), Batch size = batch_size, Capacity = buffer_size.
#
# `defaults` holds the values the paper does not give, the same for every algorithm so
# that the comparison differs only where Table 3 (or the algorithm itself) does; an
# algorithm's own `hyperparams` override them.

defaults:
  # Not in the paper: the final epsilon and how fast it is reached. Linear decay over the
  # first 30% of the run (the paper's curves settle between episodes 150 and 700 of 1000).
  exploration_final_eps: 0.05
  exploration_fraction: 0.3
  # Not in the paper: decisions collected before the first gradient step (about 5 rounds).
  learning_starts: 1000
  # Not in the paper: SB3's defaults, one gradient step every 4 decisions.
  train_freq: 4
  gradient_steps: 1
  # With tau < 1 the target network follows the online one after every step of the env
  # (SB3 applies tau every `target_update_interval` decisions, at most once per env step:
  # every 8 decisions at 8 envs). reports/ablations.md round 23 measures tau once per
  # gradient step.
  target_update_interval: 1
  max_grad_norm: 10.0

algorithms:
  lstm_dqn_her:                   # Table 3, row 1
    env_id: TZSG3D-Goal-v0        # observation || goal (docs/reading.md §8)
    # INTERPRETATION: the paper's method (Algorithm 2) is the minimax head on LSTM-DQN-HER;
    # the control experiment's four algorithms are the plain ones. `--set minimax=true`
    # puts the head on any of them. Measured, not adopted or dropped (it is the method, not
    # a reading): under the default reading the head costs every learner it was put on
    # (reports/ablations.md, rounds 12, 17 and 18; docs/reading.md §9), and round 22 puts
    # that cost on the joint-action values, not on the maximin (read again with the opponent
    # model's cross-entropy at a tenth, rounds 39-41: so on LSTM-DQN-HER, undecided on
    # LSTM-DQN at 10 seeds, where the modelled reply beats the maximin on win % all);
    # round 30's factored values
    # (`joint_head: factored`, every output learning from every decision) do not remove it,
    # so the head keeps the paper's 49 linear outputs (`joint_head` unset: `full`). Rounds
    # 32-33 (an additive game, `joint_rank: 0`, with a worst-case or an expected target)
    # still lose the chase of `straight`. Rounds 34-35 (the same game bootstrapping from a
    # uniform reply, `uniform_reply: true`) bring it back near the head-free level; at 10
    # seeds (round 37) by +19 [+2, +36] (LSTM-DQN-HER) and +29 [+3, +54] points (LSTM-DQN)
    # against `straight` over the worst-case target, both above 0. On the full
    # 49-output head a uniform reply is separated from neither the maximin nor the learner
    # without the head (round 39, 5 seeds: +8 [-12, +28] and -14 [-36, +8] points against
    # `straight`). The chase came back only with both an additive game and a target that is
    # not the worst case. All of these are diagnostics, adopted by no rule.
    minimax: true
    hyperparams:
      learning_rate: 0.001
      gamma: 0.9
      exploration_initial_eps: 0.99
      tau: 0.005
      sequence_length: 100        # "Timestep 100"
      batch_size: 512             # sequences per minibatch
      buffer_size: 1000000
      # Not in the paper: network sizes (Fig. 7 draws FC -> LSTM -> FC without widths).
      fc_before: [128]
      lstm_hidden_size: 128
      fc_after: [128]
      # Not in the paper: a gradient step per 200 decisions. A minibatch holds
      # 512 x 100 decisions, so this replays each stored decision about as often as the
      # feed-forward algorithms do (batch 1024 every 4 decisions: 256 times).
      train_freq: 200
      burn_in: 0                  # the paper: zero initial state, no burn-in
      initial_state: zero
      # docs/reading.md §8: "future" relabelling, k goals per stored sequence. Not in the
      # paper: k = 4. reports/ablations.md round 14 (`_seq20_energy_k1`, 5 seeds): k = 1
      # moves win % all by +0 [-13, +14] under the default reading, so k = 4 stays.
      goal_selection_strategy: future
      n_sampled_goal: 4
      # buffer_goal_fraction (unset: 0, every relabelled goal from later in the same round):
      # the share of relabelled sequences whose goal is achieved anywhere in the buffer, the
      # paper's "k states throughout the entire training process". reports/ablations.md
      # rounds 16-17 measure 0.5 and 1 under the default reading (docs/reading.md §9).
  lstm_dqn:                       # Table 3, row 2
    env_id: TZSG3D-v0
    minimax: false
    hyperparams:
      learning_rate: 0.001
      gamma: 0.9
      exploration_initial_eps: 0.99
      tau: 0.005
      sequence_length: 100
      batch_size: 512
      buffer_size: 1000000
      fc_before: [128]
      lstm_hidden_size: 128
      fc_after: [128]
      train_freq: 200             # as lstm_dqn_her
      burn_in: 0
      initial_state: zero
  dqn:                            # Table 3, row 3
    env_id: TZSG3D-v0
    minimax: false
    hyperparams:
      learning_rate: 0.002
      gamma: 0.95
      exploration_initial_eps: 0.99
      tau: 0.005
      batch_size: 1024
      buffer_size: 1000000
      # Not in the paper: two hidden layers as wide as the recurrent network's.
      policy_kwargs: {net_arch: [128, 128]}
  ddqn:                           # Table 3, row 4
    env_id: TZSG3D-v0
    minimax: false
    hyperparams:
      learning_rate: 0.001
      gamma: 0.91
      exploration_initial_eps: 0.99
      # tau "None": a hard copy of the online network. Not in the paper: how often; every
      # 1000 decisions (one checkpoint interval).
      tau: 1.0
      target_update_interval: 1000
      batch_size: 2048
      buffer_size: 1000000
      policy_kwargs: {net_arch: [128, 128]}
  dueling_dqn:                    # Table 3, row 5
    env_id: TZSG3D-v0
    minimax: false
    hyperparams:
      learning_rate: 0.003
      gamma: 0.93
      exploration_initial_eps: 0.99
      tau: 0.005
      batch_size: 1024
      buffer_size: 1000000
      policy_kwargs: {net_arch: [128, 128]}
