# Which reading of the game the paper's algorithms can learn: every candidate change of
# docs/reading.md (observation §4, reward §6, discounting, escape range, postures, opponents,
# zone §5, widths) as a named variant, (1) one at a time on top of the paper-literal reading
# and (2) left out one at a time from their combination, since several causes likely act
# together. Trained from fig9c against the expert (or the curriculum), evaluated from fig9c's
# fixed posture against every opponent and expert level. Regenerate: `make ablations`
# (bench reproduce ablations --profile ablation, then bench report; reports/ablations.md).
#
# The set of variants and what they are compared on (wins, kills, hits, crashes per opponent
# at the last checkpoint, 3 seeds, 95 % CIs) was fixed before any of them was run.
name: ablations
description: one change at a time on the paper-literal reading, and each left out of all of them
algorithms: [dqn, lstm_dqn_her]
scenarios: [fig9c]
training_opponent: expert
timesteps: 50000
# Five checkpoints, each playing 100 rounds against the strongest and the weakest expert
# level and the two trivial opponents: the runs are compared at the end of training, and
# the evaluation is a sixth of the cost it has with every opponent at every 5,000 decisions.
checkpoint_every: 10000
evaluation:
  opponents: [expert, expert_1, straight, random]
  rounds: 100
  seed: 0

# `bench report --only ablations` keeps the best agent of these (reports/agents/).
keep_agents: [paper, combined, combined_mixture, combined_postures_easy_first, combined_postures_easy_first_fast_eps, combined_postures_easy_first_long, combined_postures_easy_first_n8, combined_postures_easy_first_n8_lr_tenth, combined_postures_easy_first_n8_gs4, combined_postures_easy_first_n8_seq20, combined_postures_easy_first_n8_seq20_long, combined_postures_easy_first_n8_energy, combined_postures_easy_first_n8_seq20_energy,
              combined_postures_easy_first_n8_energy_600k, combined_postures_easy_first_n8_seq20_energy_600k,
              combined_postures_easy_first_n8_energy_1200k, combined_postures_easy_first_n8_seq20_energy_1200k]
# `reports/ablations.md` tabulates the win % of these (the default reading's rows) by stage
# of training: whether 300,000 decisions is where the learning stops.
growth_of: [combined_postures_easy_first_n8_energy, combined_postures_easy_first_n8_seq20_energy,
            combined_postures_easy_first_n8_energy_600k, combined_postures_easy_first_n8_seq20_energy_600k,
            combined_postures_easy_first_n8_energy_1200k, combined_postures_easy_first_n8_seq20_energy_1200k]

# The comparisons the rounds below fixed before they ran, each with where the round needed
# its interval and, in the round's own words, what that means (`bench report` reads them
# against the stored runs, in REPORT.md beside Fig. 11). A round whose reading joins two rows
# ("both ...") has one entry per row; the reading holds when all of them do. A reading that
# rests on a difference not being separated expects its interval to span 0. Later rounds
# that only add seeds to a comparison are listed with it.
findings:
  - rounds: [16]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_no_minimax_buffer_goals
    against: combined_postures_easy_first_n8_seq20_energy_no_minimax
    opponent: expert
    expect: above
    reading: with (g) - (d) spanning 0, relabelling's cost is hindsight bias (a goal achieved later in the sequence's own episode)
  - rounds: [16]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_no_minimax_buffer_goals
    against: combined_postures_easy_first_n8_seq20_energy_no_minimax_no_relabel
    opponent: expert
    expect: below
    reading: with (g) - (c) spanning 0, relabelling's cost is the real goal's small share of the replayed data
  - rounds: [18]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: expert
    expect: below
    reading: with Double DQN's row, the minimax head's cost is the head's on these learners, not tied to HER
  - rounds: [18]
    algorithm: ddqn
    variant: combined_postures_easy_first_n8_energy_minimax
    against: combined_postures_easy_first_n8_energy
    opponent: expert
    expect: below
    reading: with LSTM-DQN's row, the minimax head's cost is the head's on these learners, not tied to HER
  - rounds: [18]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: expert
    expect: spans
    reading: with Double DQN's row, the minimax head's cost is tied to HER
  - rounds: [18]
    algorithm: ddqn
    variant: combined_postures_easy_first_n8_energy_minimax
    against: combined_postures_easy_first_n8_energy
    opponent: expert
    expect: spans
    reading: with LSTM-DQN's row, the minimax head's cost is tied to HER
  - rounds: [22]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_opponent_model
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: all
    expect: above
    reading: with LSTM-DQN's row, and neither below its row without the head, the head's cost is the maximin, not the joint-action values
  - rounds: [22]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model
    against: combined_postures_easy_first_n8_seq20_energy_minimax
    opponent: all
    expect: above
    reading: with LSTM-DQN-HER's row, and neither below its row without the head, the head's cost is the maximin, not the joint-action values
  - rounds: [22]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_opponent_model
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: all
    expect: spans
    reading: with LSTM-DQN's row, the head's cost is the joint-action values themselves, not the maximin
  - rounds: [22]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model
    against: combined_postures_easy_first_n8_seq20_energy_minimax
    opponent: all
    expect: spans
    reading: with LSTM-DQN-HER's row, the head's cost is the joint-action values themselves, not the maximin
  - rounds: [30]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_factored
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: all
    expect: above
    reading: with LSTM-DQN's row, and neither below its row without the head, the factored head (rank 1) joins the default reading
  - rounds: [30]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax_factored
    against: combined_postures_easy_first_n8_seq20_energy_minimax
    opponent: all
    expect: above
    reading: with LSTM-DQN-HER's row, and neither below its row without the head, the factored head (rank 1) joins the default reading
  - rounds: [32]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_factored_rank0
    against: combined_postures_easy_first_n8_seq20_energy_no_minimax
    opponent: all
    expect: below
    reading: with LSTM-DQN's row, the worst-case target carries the head's cost (the interaction terms are gone, the reply terms and their min remain)
  - rounds: [32]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: all
    expect: below
    reading: with LSTM-DQN-HER's row, the worst-case target carries the head's cost (the interaction terms are gone, the reply terms and their min remain)
  - rounds: [34, 37]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_factored_rank0_uniform
    against: combined_postures_easy_first_n8_seq20_energy_factored_rank0
    opponent: straight
    expect: above
    reading: with LSTM-DQN's row (round 37), the worst-case target is what costs the additive game its chase of `straight`
  - rounds: [35, 37]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0_uniform
    against: combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0
    opponent: straight
    expect: above
    reading: with LSTM-DQN-HER's row (round 37), the worst-case target is what costs the additive game its chase of `straight`
  - rounds: [34]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_factored_rank0_uniform
    against: combined_postures_easy_first_n8_seq20_energy_no_minimax
    opponent: straight
    expect: below
    reading: fitting the reply terms B loses the chase of `straight` whatever the target
  - rounds: [35]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0_uniform
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: straight
    expect: below
    reading: fitting the reply terms B loses the chase of `straight` whatever the target
  - rounds: [34]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_no_minimax_opponent_model
    against: combined_postures_easy_first_n8_seq20_energy_no_minimax
    opponent: straight
    expect: below
    reading: the opponent model's cross-entropy costs the chase of `straight` by itself
  - rounds: [35]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_opponent_model_auxiliary
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: straight
    expect: below
    reading: the opponent model's cross-entropy costs the chase of `straight` by itself
  - rounds: [36, 39]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_uniform
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: straight
    expect: above
    reading: the worst-case target costs the paper's own head its chase of `straight` too
  - rounds: [36, 39]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_uniform
    against: combined_postures_easy_first_n8_seq20_energy_no_minimax
    opponent: straight
    expect: below
    reading: the paper's full head keeps a cost the target does not explain (each output fitted only where its column is flown)
  - rounds: [38, 39]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_opponent_model_auxiliary_tenth
    against: combined_postures_easy_first_n8_seq20_energy_opponent_model_auxiliary
    opponent: expert
    expect: above
    reading: the opponent model's cost scales with the term's weight, and round 22's head is to be re-read at a tenth
  - rounds: [38, 39]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_opponent_model_auxiliary_tenth
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: expert
    expect: below
    reading: even a tenth of the opponent model's cross-entropy costs the game against the expert
  - rounds: [39, 41]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model_tenth
    against: combined_postures_easy_first_n8_seq20_energy_minimax
    opponent: all
    expect: above
    reading: with the expert's row, and no row below the default, the cost of round 18's head is its maximin
  - rounds: [39, 41]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model_tenth
    against: combined_postures_easy_first_n8_seq20_energy_minimax
    opponent: expert
    expect: above
    reading: with the row on all, and no row below the default, the cost of round 18's head is its maximin
  - rounds: [39, 41]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model_tenth
    against: combined_postures_easy_first_n8_seq20_energy_minimax
    opponent: all
    expect: spans
    reading: with the expert's row, the cost of round 18's head lies in the joint-action values (without round 35's confound if the tenth costs nothing against the default)
  - rounds: [39, 41]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model_tenth
    against: combined_postures_easy_first_n8_seq20_energy_minimax
    opponent: expert
    expect: spans
    reading: with the row on all, the cost of round 18's head lies in the joint-action values (without round 35's confound if the tenth costs nothing against the default)
  - rounds: [39, 41]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model_tenth
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: all
    expect: below
    reading: the head with the opponent model at a tenth still costs LSTM-DQN against the learner without the head (the maximin reading does not hold)
  - rounds: [39, 41]
    algorithm: lstm_dqn
    variant: combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model_tenth
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: expert
    expect: below
    reading: the head with the opponent model at a tenth still costs LSTM-DQN against the learner without the head (the maximin reading does not hold)

  - rounds: [40]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_opponent_model_tenth
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: all
    expect: above
    reading: with the expert's row and round 39's, and no row below the learner without the head, the head's cost is its maximin
  - rounds: [40]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_opponent_model_tenth
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: expert
    expect: above
    reading: with the row on all and round 39's, and no row below the learner without the head, the head's cost is its maximin
  - rounds: [40]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_opponent_model_tenth
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: all
    expect: spans
    reading: with the expert's row and round 39's, the head's cost lies in the joint-action values
  - rounds: [40]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_opponent_model_tenth
    against: combined_postures_easy_first_n8_seq20_energy
    opponent: expert
    expect: spans
    reading: with the row on all and round 39's, the head's cost lies in the joint-action values
  - rounds: [40]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_opponent_model_tenth
    against: combined_postures_easy_first_n8_seq20_energy_no_minimax
    opponent: all
    expect: below
    reading: the paper's head with the opponent model at a tenth still costs LSTM-DQN-HER against the learner without the head (the maximin reading does not hold)
  - rounds: [40]
    algorithm: lstm_dqn_her
    variant: combined_postures_easy_first_n8_seq20_energy_opponent_model_tenth
    against: combined_postures_easy_first_n8_seq20_energy_no_minimax
    opponent: expert
    expect: below
    reading: the paper's head with the opponent model at a tenth still costs LSTM-DQN-HER against the learner without the head (the maximin reading does not hold)

variants:
  # ---- the two readings compared --------------------------------------------------------
  paper:
    description: the paper-literal reading (the shipped configs)
    set: {}
  combined:
    description: every learner-side candidate below at once
    set: &combined
      scenario.observation.kind: egocentric
      scenario.reward.env_reading: per_hit
      scenario.reward.blood_reading: change
      gamma: 0.99
      scenario.escape_range_m: 30000.0
      scenario.randomize: {enabled: true, position_m: 2000.0, altitude_m: 500.0, heading_deg: 180.0, speed_mps: 50.0}
      opponent_curriculum: [[0, expert_1], [10000, expert_2], [20000, expert_3], [30000, expert]]
  combined_short_sequences:
    description: combined, LSTM trained on 20-decision sequences 5x as often (same decisions replayed per step of play)
    algorithms: [lstm_dqn_her]
    set:
      <<: *combined
      sequence_length: 20
      train_freq: 40

  # ---- one change at a time on the paper-literal reading ---------------------------------
  egocentric:
    description: own attitude and the opponent in own axes instead of the 14 unsigned values
    algorithms: [dqn]
    set: {scenario.observation.kind: egocentric}
  per_hit:
    description: r0 for each hit (Eq. 11 read as a zone reward) instead of at the kill only
    algorithms: [dqn]
    set: {scenario.reward.env_reading: per_hit}
  blood_change:
    description: r_blood as the change of the health difference instead of its level
    algorithms: [dqn]
    set: {scenario.reward.blood_reading: change}
  gamma_099:
    description: gamma 0.99 instead of Table 3's 0.9-0.95
    algorithms: [dqn]
    set: {gamma: 0.99}
  escape_30km:
    description: escape range 30 km instead of 10 km
    algorithms: [dqn]
    set: {scenario.escape_range_m: 30000.0}
  randomized:
    description: training from postures randomized around fig9c (+-2 km, +-180 deg), evaluated from fig9c
    algorithms: [dqn]
    set:
      scenario.randomize: {enabled: true, position_m: 2000.0, altitude_m: 500.0, heading_deg: 180.0, speed_mps: 50.0}
  curriculum:
    description: training against expert levels 1, 2, 3 then the expert (10,000 decisions each)
    algorithms: [dqn]
    set:
      opponent_curriculum: [[0, expert_1], [10000, expert_2], [20000, expert_3], [30000, expert]]
  shaping_tenth:
    description: the angle, distance and speed terms at a tenth of their weight
    algorithms: [dqn]
    set: {scenario.reward.shaping_scale: 0.1}
  rear_zone:
    description: Eq. 11's aspect term kept (HCA < 30 deg for a hit); changes the game, not only the learner
    algorithms: [dqn]
    set: {scenario.weapon_zone.variants.calibrated.aspect_max_deg: 30.0}
  paper_widths:
    description: two hidden layers of 256 and the 49-output joint-action head, as the paper states
    algorithms: [dqn]
    set: {policy_kwargs: {net_arch: [256, 256]}, minimax: true}

  # ---- each change left out of the combination -------------------------------------------
  combined_without_egocentric:
    algorithms: [dqn]
    set: {<<: *combined, scenario.observation.kind: paper}
  combined_without_per_hit:
    algorithms: [dqn]
    set: {<<: *combined, scenario.reward.env_reading: kill}
  combined_without_blood_change:
    algorithms: [dqn]
    set: {<<: *combined, scenario.reward.blood_reading: level}
  combined_without_gamma_099:
    algorithms: [dqn]
    set: {<<: *combined, gamma: 0.95}
  combined_without_escape_30km:
    algorithms: [dqn]
    set: {<<: *combined, scenario.escape_range_m: 10000.0}
  combined_without_randomized:
    algorithms: [dqn]
    set: {<<: *combined, scenario.randomize: {enabled: false}}
  combined_without_curriculum:
    algorithms: [dqn]
    set: {<<: *combined, opponent_curriculum: null}

  # ---- changes of the game itself (the zone above, the aircraft here): one at a time, and
  # added to the combination
  energy:
    description: lift limit and drag (docs/reading.md §2 energy) instead of bare load factors
    algorithms: [dqn]
    set: {aircraft.energy.enabled: true}
  combined_energy:
    description: combined, with lift limit and drag
    algorithms: [dqn]
    set: {<<: *combined, aircraft.energy.enabled: true}
  combined_rear_zone:
    description: combined, with Eq. 11's aspect term in the zone
    algorithms: [dqn]
    set: {<<: *combined, scenario.weapon_zone.variants.calibrated.aspect_max_deg: 30.0}
  paper_network:
    description: the recurrent network at the paper's width (FC 256, LSTM 256, FC 256) and its squared loss (Eq. 22)
    algorithms: [lstm_dqn_her]
    set: {fc_before: [256], lstm_hidden_size: 256, fc_after: [256], loss: mse}

  # ---- round 2, added after round 1 (paper, combined, the leave-one-outs) had run: agents
  # trained against the expert or its levels beat the weak levels and never the trivial
  # opponents (0/100 against `straight`), which they never met in training. The mixture
  # draws each training round's opponent from every kind (straight, random, pursuit, evade,
  # the levels, the expert).
  combined_mixture:
    description: combined, training against a mixture of every opponent instead of the curriculum
    set: {<<: *combined, opponent_curriculum: null, opponent: mixture}
  combined_postures:
    description: combined, training from easier postures first (on the target's tail at 800 m, then offset up to 1.5 km and 90 deg, then fig9c randomized)
    set:
      <<: *combined
      posture_curriculum: &postures
        - [0, {red.position_xyz_m: [0.0, 0.0, -6000.0], red.heading_deg: 0.0, blue.position_xyz_m: [800.0, 0.0, -6000.0], blue.heading_deg: 0.0, randomize: {enabled: true, position_m: 300.0, altitude_m: 100.0, heading_deg: 30.0, speed_mps: 30.0}}]
        - [10000, {red.position_xyz_m: [0.0, 0.0, -6000.0], red.heading_deg: 0.0, blue.position_xyz_m: [1000.0, 0.0, -6000.0], blue.heading_deg: 0.0, randomize: {enabled: true, position_m: 1500.0, altitude_m: 300.0, heading_deg: 90.0, speed_mps: 50.0}}]
        - [25000, {}]

  # ---- round 3, added after round 2 (the mixture; combined_postures was written in round 2
  # and had not run): no agent of rounds 1-2 scored a hit (0.01 hits a round). The easy
  # postures and the mixture together: the kills a learner is handed on the tail of
  # `straight` or `random`, then the same opponents from farther away.
  combined_postures_mixture:
    description: combined_postures, training against the mixture of every opponent instead of the curriculum
    set:
      <<: *combined
      opponent_curriculum: null
      opponent: mixture
      posture_curriculum: *postures

  # ---- round 4, added after the DQN runs of round 3: still no hits from the easy postures
  # against the curriculum or the mixture, while a one-seed check (DQN, combined, 20,000
  # decisions, 800 m behind `straight`) won 90 % of its training rounds from 5,000
  # decisions on. The opponents that can be killed first, then every kind; and the same with
  # epsilon's decay over the first stage only (10 % of the run instead of 30 %: at 30 % the
  # first stage is played at epsilon 0.99 to 0.37).
  combined_postures_easy_first:
    description: combined_postures, against `straight`, then `random`, then the mixture (0, 10,000, 25,000 decisions)
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
  combined_postures_easy_first_fast_eps:
    description: combined_postures_easy_first with epsilon decayed over 10 % of the run
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      exploration_fraction: 0.1

  # ---- round 5, fixed before round 4 had finished: the same training 3x as long (the
  # largest DQN budget this machine runs in an afternoon), epsilon decayed over the same
  # first 15,000 decisions. First written at 200,000 decisions; cut to 150,000 for time
  # after that launch was lost to a broken environment, before any of it had been seen.
  combined_postures_easy_first_long:
    description: combined_postures_easy_first trained for 150,000 decisions (epsilon's decay over the same first 15,000)
    algorithms: [dqn]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 150000
      exploration_fraction: 0.1

  # ---- round 6, fixed before it ran, after round 5 (one seed of three learned the chase of
  # `straight`): the same training collected from 8 rounds at once (issue 13's cheaper
  # decisions). SB3 counts train_freq and target_update_interval in steps of the vector env,
  # so one gradient step per 32 decisions instead of per 4: the replay ratio divided by 8, a
  # hyperparameter measured here against round 5 at equal decisions (the first 150,000),
  # then carried on to the paper's 300,000. Epsilon decays over the same first 15,000.
  # Double and Dueling DQN, then the two recurrent algorithms, were added after the DQN
  # runs had finished (every algorithm of the done-when; the reading is unchanged). For the
  # recurrent ones the same rule gives a gradient step per 1,600 decisions instead of 200,
  # measured against their round-4 runs (one env, combined_postures_easy_first, 50,000).
  # Those recurrent runs stored here trained to 300,800 decisions: SB3 ends a rollout only
  # after train_freq steps of the vector env (1,600 decisions), since fixed (runs stop at
  # their total).
  combined_postures_easy_first_n8:
    description: combined_postures_easy_first_long from 8 rounds at once (a gradient step per 32 decisions; recurrent per 1,600), to 300,000 decisions
    algorithms: [dqn, ddqn, dueling_dqn, lstm_dqn, lstm_dqn_her]
    compared_with: [combined_postures_easy_first_long, combined_postures_easy_first]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8

  # ---- round 7, fixed before it ran, after round 6: Double DQN came closest to the bar,
  # and consecutive checkpoints of one run flip between 0 and 100 wins against `straight`.
  # One change at a time on round 6's reading, Double DQN only (the cheapest algorithm that
  # came close), compared with its round-6 runs at equal decisions on the same measures:
  # the learning rate a tenth of Table 3's (smaller steps between checkpoints), and four
  # gradient steps per step of the 8-env vector (one per 8 decisions instead of 32, half the
  # one-env replay ratio). The recurrent algorithms are not in this round: at the one-env
  # replay ratio a 300,000-decision run costs over an hour each (round 6's recurrent
  # gradient steps took about 2.8 s; 1,500 of them).
  combined_postures_easy_first_n8_lr_tenth:
    description: combined_postures_easy_first_n8 with the learning rate a tenth of Table 3's (Double DQN, 0.0001)
    algorithms: [ddqn]
    compared_with: [combined_postures_easy_first_n8]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      learning_rate: 0.0001
  combined_postures_easy_first_n8_gs4:
    description: combined_postures_easy_first_n8 with 4 gradient steps per vector step (Double DQN, one per 8 decisions)
    algorithms: [ddqn]
    compared_with: [combined_postures_easy_first_n8]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      gradient_steps: 4

  # ---- round 8, fixed before it ran, after round 6 (the recurrent runs: no chase of
  # `straight`, 187 gradient steps in 300,000 decisions at 8 envs). The one-env frequency of
  # Table 3's gradient step (one per 200 decisions) on sequences of 20 decisions instead of
  # 100: 8x the gradient steps of round 6 for 1.6x its replayed decisions, since at the
  # one-env replay ratio a run costs over an hour. LSTM-DQN-HER only (the paper's
  # method), to 150,000 decisions (epsilon's decay over the same first 15,000), compared
  # with round 6's runs cut to the same 150,000. LSTM-DQN was added while the first
  # LSTM-DQN-HER run was training, before any result of it was seen (every algorithm of
  # the done-when; the reading is unchanged).
  combined_postures_easy_first_n8_seq20:
    description: combined_postures_easy_first_n8 with 20-decision sequences and a gradient step per 200 decisions (recurrent algorithms, to 150,000)
    algorithms: [lstm_dqn, lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 150000
      exploration_fraction: 0.1
      n_envs: 8
      sequence_length: 20
      train_freq: 25

  # ---- round 9, fixed after round 8 (both recurrent algorithms +19 to +21 points of win %
  # all at 150,000 decisions against round 6 cut to the same budget, intervals above 0) and
  # before it ran: the same training carried on to the paper's 300,000 decisions (epsilon's
  # decay over the same first 15,000), compared with round 6 at equal decisions.
  # LSTM-DQN-HER runs first; LSTM-DQN's runs follow as time allows (one of three ran; the
  # other two were stopped to free the machine for the test suite).
  combined_postures_easy_first_n8_seq20_long:
    description: combined_postures_easy_first_n8_seq20 carried on to 300,000 decisions
    algorithms: [lstm_dqn, lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25

  # ---- round 10, fixed after round 9 and before it ran. A losing checkpoint of round 7
  # (Double DQN, lr_tenth seed 2 at 250,000 decisions) traced against `straight` from fig9c
  # turns back within 15 s, then flies the chase inverted at 365 m/s and never accelerates:
  # it closes at 15 m/s from 8 km and the round times out. A winning checkpoint of the same
  # run flies the same turn, rolls upright, accelerates to 450 m/s and kills at 103 s. The
  # hits that pay for accelerating come 60-90 decisions after it, and a one-step TD target
  # carries them back one decision per update. n-step returns (n = 5, R2D2's value; Rainbow
  # uses 3) carry them back five. Not the paper's algorithms (Table 3 and Algorithm 2 use
  # one-step targets), so a candidate for a reading's hyperparameters only if it moves the
  # win rate. Double DQN (SB3's n-step replay buffer) and LSTM-DQN-HER (n-step targets
  # inside each replayed sequence), 3 seeds, compared with the default reading's runs at
  # equal decisions (round 6's Double DQN, round 9's LSTM-DQN-HER) on win % all, against
  # `straight` and against the expert.
  combined_postures_easy_first_n8_nstep5:
    description: combined_postures_easy_first_n8 with 5-step returns (Double DQN)
    algorithms: [ddqn]
    compared_with: [combined_postures_easy_first_n8]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      n_steps: 5
  combined_postures_easy_first_n8_seq20_nstep5:
    description: combined_postures_easy_first_n8_seq20_long with 5-step returns inside each sequence (LSTM-DQN-HER)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_long]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      n_steps: 5

  # ---- round 11, fixed after round 10's Double DQN runs and before any of these ran. A
  # checkpoint of round 10 (Double DQN, seed 0 at 300,000) traced against the expert from
  # fig9c: the expert bleeds to 80-150 m/s and turns inside red, which holds 366 m/s; red
  # takes two hits and the round times out. Without lift and drag a 9 g turn at the 80 m/s
  # floor has a 73 m radius, so slowing down beats any position (docs/reading.md §2,
  # energy). The lift limit and drag on top of the default reading (round 6; round 9's
  # recurrent update). This changes the game, the opponents' included: the experts still
  # beat `straight` in 100 of 100 rounds from every posture under it and expert vs expert
  # stays even (48-46 from fig9c; bare 51-37). DQN, Double DQN and LSTM-DQN-HER, 3 seeds,
  # compared with the default reading's runs at equal decisions on win % all, against
  # `straight` and against the expert. The rule for the default reading was written after
  # the Double DQN runs and the first LSTM-DQN-HER run had finished, before the rest: the
  # energy model joins the default if one algorithm's win % all moves up and none moves
  # down (a game rule is one for every algorithm, or Fig. 11 compares different games).
  combined_postures_easy_first_n8_energy:
    description: combined_postures_easy_first_n8 with lift limit and drag (DQN, Double DQN; Dueling DQN in round 12)
    algorithms: [dqn, ddqn, dueling_dqn]
    compared_with: [combined_postures_easy_first_n8]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      aircraft.energy.enabled: true
  combined_postures_easy_first_n8_seq20_energy:
    description: combined_postures_easy_first_n8_seq20_long with lift limit and drag (LSTM-DQN-HER; LSTM-DQN in round 12)
    algorithms: [lstm_dqn, lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_long]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true

  # ---- round 12, fixed after round 11 and before any of it ran. Under the default reading
  # (round 11's energy rows) LSTM-DQN-HER wins 1 [0, 4] % against the expert and 0 against
  # `straight` at 300,000 decisions, where Double DQN wins 36 and 94. Its update takes a
  # gradient step per 200 decisions (1,500 in a run) where Double DQN's takes one per 32
  # (9,375), and every replayed sequence starts from a zero recurrent state although the
  # acting network's state 20 decisions into a round is not zero. One change at a time on
  # `_seq20_energy` (the default reading's LSTM-DQN-HER): (a) a gradient step per 48
  # decisions (train_freq 6 at 8 envs: 6,250 steps, 4.2x); (b) the sequence's initial state
  # stored from acting (R2D2; kept every 10 decisions and replayed from there without
  # gradient) instead of zero. 3 seeds, compared with `_seq20_energy` at equal decisions on
  # win % all, against `straight` and against the expert. Rule, written with the round: a
  # change joins the default reading's recurrent update (both recurrent algorithms) if
  # LSTM-DQN-HER's win % all interval of the difference lies above 0. Dueling DQN and
  # LSTM-DQN were added to round 11's variants (the default reading's rows for them, which
  # round 11 did not run); no rule rests on them. (c), added while the first runs of (a)
  # and (b) were training, before any result of them was seen: LSTM-DQN-HER without the
  # minimax head (HER on LSTM-DQN), so that LSTM-DQN, (c) and `_seq20_energy` separate the
  # paper's two additions to LSTM-DQN, relabelled goals and the head of Algorithm 2. No rule
  # rests on (c): the head is part of the paper's method, not of a reading.
  combined_postures_easy_first_n8_seq20_energy_tf6:
    description: combined_postures_easy_first_n8_seq20_energy with a gradient step per 48 decisions (LSTM-DQN-HER)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 6
      aircraft.energy.enabled: true
  combined_postures_easy_first_n8_seq20_energy_stored:
    description: combined_postures_easy_first_n8_seq20_energy with each sequence starting from the acting network's stored state (LSTM-DQN-HER)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      initial_state: stored
  combined_postures_easy_first_n8_seq20_energy_no_minimax:
    description: combined_postures_easy_first_n8_seq20_energy without the minimax head (LSTM-DQN-HER; HER on LSTM-DQN)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      minimax: false

  # ---- round 13, fixed after round 12 and before it ran. Under the default reading
  # LSTM-DQN wins 48 [24, 73] % against the expert and HER on it (round 12's (c), no minimax
  # head) 3 [0, 7]; the two configs differ only in the Goal env (the desired goal appended
  # to the observation, the goal bonus in the reward) and the relabelling, which replaces
  # the goal of 4 in 5 replayed sequences (n_sampled_goal 4) by one achieved later, so the
  # Q-function sees the real goal, the one it acts on in evaluation, in a fifth of its data.
  # (d): (c) with n_sampled_goal 0: the Goal env without relabelling. 3 seeds, compared with
  # (c) and with LSTM-DQN at equal decisions on win % against the expert and win % all. If
  # (d) is near LSTM-DQN the relabelling is the cost; if near (c), the goal input and bonus.
  # No rule rests on it (HER is part of the paper's method).
  combined_postures_easy_first_n8_seq20_energy_no_minimax_no_relabel:
    description: combined_postures_easy_first_n8_seq20_energy_no_minimax with no relabelled sequences (LSTM-DQN on the Goal env)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_no_minimax]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      minimax: false
      n_sampled_goal: 0

  # ---- round 14, fixed after round 13 and before it ran. Round 13 put most of HER's cost
  # against the expert on relabelling, by point estimate, with intervals over 3 seeds that
  # span 0; every recurrent row's interval against the expert is about 50 points wide. The
  # paper gives no relabelling ratio: k = 4 (4 in 5 sampled sequences relabelled) is ours
  # (docs/reading.md, HER k). (e): the default reading's LSTM-DQN-HER, minimax head
  # included, with k = 1 (1 in 2 relabelled), 5 seeds. Rule, written with the round: k = 1
  # replaces k = 4 in the default reading if LSTM-DQN-HER's win % all interval of the
  # difference against `_seq20_energy` at 5 seeds lies above 0. Seeds 3 and 4 are added to
  # `_seq20_energy` (LSTM-DQN and LSTM-DQN-HER), to round 12's (c) and round 13's (d), and
  # to `_energy` (DQN, Double DQN, Dueling DQN), so that every default-reading row and the
  # split of HER's cost rest on 5 seeds. No other rule rests on this round.
  combined_postures_easy_first_n8_seq20_energy_k1:
    description: combined_postures_easy_first_n8_seq20_energy with one relabelled goal in two sampled sequences (LSTM-DQN-HER, n_sampled_goal 1)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      n_sampled_goal: 1

  # ---- round 15, fixed after round 14 and before it ran. Under the default reading the
  # training opponent is the mixture of every opponent from 25,000 decisions on, so the
  # expert, the paper's only training opponent and the one its 40-60 % are measured against,
  # plays 1 training round in 8; every algorithm's win % against it from fig9c is 1-42 at
  # 300,000 decisions. (f): the default reading with the expert as the only training
  # opponent from 150,000 decisions (half the run) on, every algorithm, 3 seeds, compared
  # with the default reading's rows (5 seeds) at equal decisions on win % all and against
  # the expert. Rule, written with the round: the expert stage joins the default reading
  # (every algorithm; the curriculum is one for all) if one algorithm's win % all interval
  # of the difference lies above 0 and none lies below 0. Seeds 3 and 4 are added to round
  # 12's `_seq20_energy_stored`, the confirmation its rule needs (`readings.yaml`); it joins
  # the default reading's recurrent update if LSTM-DQN-HER's win % all interval of the
  # difference against `_seq20_energy`, 5 seeds each, lies above 0.
  combined_postures_easy_first_n8_energy_expert_last:
    description: combined_postures_easy_first_n8_energy with the expert as the only training opponent from 150,000 decisions (DQN, Double DQN, Dueling DQN)
    algorithms: [dqn, ddqn, dueling_dqn]
    compared_with: [combined_postures_easy_first_n8_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture], [150000, expert]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      aircraft.energy.enabled: true
  combined_postures_easy_first_n8_seq20_energy_expert_last:
    description: combined_postures_easy_first_n8_seq20_energy with the expert as the only training opponent from 150,000 decisions (LSTM-DQN, LSTM-DQN-HER)
    algorithms: [lstm_dqn, lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture], [150000, expert]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true

  # ---- round 16, fixed after round 15 and before it ran. Relabelling is what costs HER
  # under the default reading: (c) (HER on LSTM-DQN, no head) wins 4 [1, 6] % against the
  # expert, (d) (the same without relabelling) 38 [14, 62], 5 seeds each. Two accounts of
  # why: (i) a goal achieved later in the sequence's own episode tells the Q-function how
  # that episode goes on (hindsight bias: in a game with a stochastic opponent, a value
  # conditioned on the achieved future is not the value of the state), or (ii) the real
  # goal, the one evaluation acts on, is in a fifth of the replayed data and the goal input
  # varies. (g): (c) with every relabelled goal drawn from anywhere in the buffer
  # (`buffer_goal_fraction: 1`, any episode): the same share relabelled and the same
  # variation of the goal input, but no link to the sequence's future. 5 seeds, compared
  # with (c) and (d) on win % against the expert. If (g) - (c) lies above 0 and (g) - (d)
  # spans 0, the cost is (i); if (g) - (c) spans 0 and (g) - (d) lies below 0, it is (ii);
  # otherwise it is undecided. No rule rests on (g). (h): the default reading's
  # LSTM-DQN-HER, head included, relabelled as the paper's Algorithm 1 says, "k state
  # sequences in the same round" and "k states throughout the entire training process":
  # half the relabelled goals from later in the same round, half from anywhere in the
  # buffer (`buffer_goal_fraction: 0.5`), 5 seeds. Rule, written with the round: 0.5
  # replaces the default's 0 (same-round goals only) in the default reading's LSTM-DQN-HER
  # if its win % all interval of the difference against `_seq20_energy`, 5 seeds each,
  # lies above 0. Both runs log, per goal source, how often a replayed sequence reaches its
  # goal (`her/*` in each run's tensorboard log).
  combined_postures_easy_first_n8_seq20_energy_no_minimax_buffer_goals:
    description: combined_postures_easy_first_n8_seq20_energy_no_minimax with every relabelled goal drawn from anywhere in the buffer (LSTM-DQN-HER, no head)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_no_minimax, combined_postures_easy_first_n8_seq20_energy_no_minimax_no_relabel]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      minimax: false
      buffer_goal_fraction: 1.0
  combined_postures_easy_first_n8_seq20_energy_paper_goals:
    description: combined_postures_easy_first_n8_seq20_energy with half the relabelled goals from the same round and half from anywhere in the buffer (LSTM-DQN-HER, the paper's Algorithm 1)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      buffer_goal_fraction: 0.5

  # ---- round 17, fixed after round 16 and before it ran. Round 16 put relabelling's cost on
  # the hindsight in same-episode goals: without the head, goals drawn from anywhere in the
  # buffer win 34 [17, 52] % against the expert, +31 [+14, +48] over same-episode goals and
  # -4 [-29, +22] against no relabelling, and the goal probe finds the value following the
  # goal far less (goal spread 0.42 against 2.15). The paper's half-and-half mix, head
  # included, moved win % all by -4 [-17, +8]. (i): the default reading's LSTM-DQN-HER,
  # minimax head included, with every relabelled goal from anywhere in the buffer (the
  # paper's "k states throughout the entire training process" without its same-round half),
  # 5 seeds. Rule, written with the round: `buffer_goal_fraction: 1` replaces 0 in the
  # default reading's LSTM-DQN-HER if its win % all interval of the difference against
  # `_seq20_energy`, 5 seeds each, lies above 0.
  combined_postures_easy_first_n8_seq20_energy_buffer_goals:
    description: combined_postures_easy_first_n8_seq20_energy with every relabelled goal drawn from anywhere in the buffer (LSTM-DQN-HER, head included)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      buffer_goal_fraction: 1.0

  # ---- round 18, fixed after round 17 and before it ran. With relabelled goals drawn from
  # anywhere in the buffer, the minimax head costs LSTM-DQN-HER 30 [12, 47] points against
  # the expert (17 (i) against 16 (g), 5 seeds each), and the default reading's LSTM-DQN-HER
  # (head, same-episode goals) wins 1 %. Is that cost the head's, on any learner, or HER's
  # with the head? (j): the default reading's LSTM-DQN with the minimax head; (k): the
  # default reading's Double DQN with the minimax head (the feed-forward joint-action
  # network of `algos/minimax_dqn.py`). 5 seeds each, compared with the default rows of the
  # same algorithm on win % against the expert and win % all. If both differences against
  # the expert lie below 0, the head's cost is the head's on these learners; if both span 0,
  # it is tied to HER; otherwise undecided. No rule rests on round 18: the head is part of
  # the paper's method, not of a reading. Every head run is also read by `bench probe
  # head`, fixed with the round: at each decision of 10 greedy rounds against the expert
  # from fig9c, how mixed the maximin strategy is, how often the column the strategy is
  # valued at (the opponent's best reply) is the expert's actual action, and how the
  # maximin value compares with the value of the action against the actual reply and with
  # the discounted return the round went on to pay.
  combined_postures_easy_first_n8_seq20_energy_minimax:
    description: combined_postures_easy_first_n8_seq20_energy with the minimax head (LSTM-DQN)
    algorithms: [lstm_dqn]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      minimax: true
  combined_postures_easy_first_n8_energy_minimax:
    description: combined_postures_easy_first_n8_energy with the minimax head (Double DQN)
    algorithms: [ddqn]
    compared_with: [combined_postures_easy_first_n8_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      aircraft.energy.enabled: true
      minimax: true

  # ---- round 19, fixed while round 18 trained, before any of its results and before this
  # round ran. `bench probe head`'s value columns, read on the default reading's finished
  # runs (10 greedy rounds against the expert from fig9c, last checkpoint), find every
  # algorithm's value nearly flat: its standard deviation over decisions is 2.6 to 9 while
  # the discounted returns it predicts run from -100 to +230, its correlation with them is
  # 0.1 to 0.3, and one decision before a kill (+100) or a crash (-100) LSTM-DQN's value is
  # about 45 either way. The training loss is SB3's Huber loss, whose gradient is bounded by
  # 1: a rare TD error of 100 (the outcome's reward, a fraction of a percent of the replayed
  # transitions) pulls no harder than an error of 1, so the outcome is fitted slowly if at
  # all. The paper's loss (Eq. 22) is the squared one. (l): the default reading's LSTM-DQN
  # and LSTM-DQN-HER with `loss: mse`, 5 seeds each, compared with `_seq20_energy` (5 seeds
  # each) on win % all and against the expert. Rule, written with the round: `mse` replaces
  # `huber` in the default reading's recurrent rows if LSTM-DQN-HER's win % all interval of
  # the difference lies above 0 and LSTM-DQN's does not lie below 0. The mechanism is read
  # by `bench probe head` on both: the squared loss should raise the spread of the value
  # and its correlation with the return; if it wins without either rising, the account
  # above is not why.
  combined_postures_easy_first_n8_seq20_energy_mse:
    description: combined_postures_easy_first_n8_seq20_energy with the paper's squared TD loss (Eq. 22) instead of Huber (LSTM-DQN, LSTM-DQN-HER)
    algorithms: [lstm_dqn, lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      loss: mse
  # (m), added to round 19 before any of its runs started: Double DQN, whose value is as
  # flat (spread 2.6, correlation 0.26), with the squared loss (now a switch of
  # `TDTargetDQN`, so of Double DQN and every minimax head; SB3's own DQN, the `dqn` and
  # `dueling_dqn` rows, keeps Huber). 5 seeds, compared with `_energy` (5 seeds). Rule: `mse`
  # replaces `huber` in the default reading's Double DQN if its win % all interval of the
  # difference lies above 0.
  combined_postures_easy_first_n8_energy_mse:
    description: combined_postures_easy_first_n8_energy with the paper's squared TD loss (Eq. 18) instead of Huber (Double DQN)
    algorithms: [ddqn]
    compared_with: [combined_postures_easy_first_n8_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      aircraft.energy.enabled: true
      loss: mse

  # ---- round 20, fixed after round 19 and before it ran. The greedy policy of every
  # default-reading run flips from checkpoint to checkpoint: against `straight` from fig9c
  # (a deterministic round but for the sensor's frame times) a checkpoint wins 100 of 100
  # rounds and the next, 10,000 decisions later, crashes in 100 of 100 or draws them all.
  # Over the last 20 % of the checkpoints (each checkpoint's evaluation, the run's `eval/`
  # files), the standard deviation of one run's win % against `straight` is 39 points for
  # DQN and LSTM-DQN and 17 for Double DQN, and against the expert 17-20 points for all
  # three; 40 % of DQN's and LSTM-DQN's consecutive
  # checkpoints differ by 50 points or more against `straight`. The learning rate is
  # constant (Table 3's, 1e-3 to 3e-3), and the values of the actions differ by a tenth of
  # a point (round 18's probe), so each step's noise can change the greedy action. (n):
  # the default reading's rows with the learning rate falling linearly to 0 at the last
  # decision (`learning_rate_final: 0`), 5 seeds each of LSTM-DQN-HER, LSTM-DQN, Double DQN
  # and DQN (Dueling DQN, 5 seeds, when time allows), compared with the default rows of the
  # same algorithm (5 seeds each) on win % all, Welch intervals. Rule, written with the
  # round: `learning_rate_final: 0` joins the default reading for every algorithm if the
  # interval of the difference lies above 0 for at least two of the algorithms run and
  # below 0 for none; otherwise the learning rate stays constant. The mechanism is read on
  # the same runs: the within-run standard deviation of win % against `straight` and
  # against the expert over the last 20 % of checkpoints should fall; if the win rate rises
  # without it falling, the account above is not why.
  combined_postures_easy_first_n8_seq20_energy_lr_decay:
    description: combined_postures_easy_first_n8_seq20_energy with the learning rate falling linearly to 0 at the last decision (LSTM-DQN, LSTM-DQN-HER)
    algorithms: [lstm_dqn, lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      learning_rate_final: 0.0
  combined_postures_easy_first_n8_energy_lr_decay:
    description: combined_postures_easy_first_n8_energy with the learning rate falling linearly to 0 at the last decision (DQN, Double DQN, Dueling DQN)
    algorithms: [dqn, ddqn, dueling_dqn]
    compared_with: [combined_postures_easy_first_n8_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      aircraft.energy.enabled: true
      learning_rate_final: 0.0

  # ---- round 21, fixed while round 20 trained, before any of its results. The shaped
  # terms are levels and nearly always positive (r_a in [0, 1], r_v >= 0.1): in 10 greedy
  # rounds of the default reading's Double DQN (seeds 0-2, last checkpoint, against the
  # expert and `straight` from fig9c), the reward of a decision without a hit averages
  # 0.45-0.51. At gamma 0.99 that is an annuity worth about 0.5 / (1 - 0.99) = 48 from any
  # state of a long round, the value round 19's probe found everywhere (45-52), while the
  # hits that decide a round (+-100 each) move it by a few points. (o): the default
  # reading's rows with the angle, distance and speed terms at a tenth of their weight
  # (`scenario.reward.shaping_scale: 0.1`; r0 and r_blood unchanged), 3 seeds each of
  # LSTM-DQN-HER, LSTM-DQN and Double DQN (seeds 3-4 when time allows), compared with the
  # default rows (5 seeds each) on win % all, Welch intervals. Rule, written with the
  # round: the tenth joins the default reading if the interval of the difference lies
  # above 0 for at least two of the three and below 0 for none; otherwise the shaping
  # keeps its weight. Mechanism, read by `bench probe head` against the expert: the
  # correlation of the value with the discounted return should rise; if the win rate rises
  # without it, the account above is not why.
  combined_postures_easy_first_n8_seq20_energy_shaping_tenth:
    description: combined_postures_easy_first_n8_seq20_energy with the angle, distance and speed terms at a tenth of their weight (LSTM-DQN, LSTM-DQN-HER)
    algorithms: [lstm_dqn, lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      scenario.reward.shaping_scale: 0.1
  combined_postures_easy_first_n8_energy_shaping_tenth:
    description: combined_postures_easy_first_n8_energy with the angle, distance and speed terms at a tenth of their weight (Double DQN)
    algorithms: [ddqn]
    compared_with: [combined_postures_easy_first_n8_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      aircraft.energy.enabled: true
      scenario.reward.shaping_scale: 0.1

  # ---- round 22, fixed while round 20 trained, before any result of rounds 20-21. Round 18
  # found that the minimax head costs every learner it is put on, and its probe that the
  # maximin hedges against replies the opponent never makes. Is the cost the maximin (in
  # acting and in the target) or the joint-action values themselves (|U| x |V| = 49
  # outputs, each fitted from a seventh of the data)? (p): the default reading's
  # LSTM-DQN-HER, (q): round 18's LSTM-DQN with the head, each keeping the joint-action
  # values but acting and bootstrapping as the best response to a learned model of the
  # opponent's action (`opponent_model: true`, a cross-entropy head on the same network;
  # outside the paper's method). 5 seeds each, compared on win % all and against the
  # expert with the same algorithm's maximin row (the default LSTM-DQN-HER; round 18's (j))
  # and its row without the head (`_no_minimax`; the default LSTM-DQN). Reading, written
  # with the round: if both beat their maximin rows (interval of the difference above 0)
  # and neither falls below its row without the head, the head's cost is the maximin; if
  # both stay with their maximin rows (intervals spanning 0), it is the joint-action
  # values; otherwise undecided. No rule rests on round 22: the default reading keeps the
  # paper's head.
  combined_postures_easy_first_n8_seq20_energy_opponent_model:
    description: combined_postures_easy_first_n8_seq20_energy with the head acting and bootstrapping as the best response to a learned opponent model instead of the maximin (LSTM-DQN-HER; not the paper's method)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      opponent_model: true
  combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model:
    description: combined_postures_easy_first_n8_seq20_energy_minimax with the head acting and bootstrapping as the best response to a learned opponent model instead of the maximin (LSTM-DQN; not the paper's method)
    algorithms: [lstm_dqn]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_minimax]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      minimax: true
      opponent_model: true

  # ---- round 23, fixed while rounds 20 and 22 finished their seeds 3-4, before any of this
  # round ran. Table 3's tau = 0.005 is applied by SB3 at every step of the vector env
  # (`target_update_interval: 1`, i.e. every 8 decisions at 8 envs), not at every gradient
  # step as the soft update is usually read (Lillicrap et al.). The recurrent rows take a
  # gradient step every 25 env steps, so their target network moves 1 - 0.995^25 = 12 % of
  # the way to the online network between two gradient steps: a time constant of 8.5
  # gradient steps (1,700 decisions; at the paper's one env and train_freq 200, 1.6 steps),
  # so the bootstrap is close to the online network itself, and the double estimator of the
  # target close to a single one. The feed-forward rows (a gradient step every 4 env steps)
  # have 50 gradient steps; Double DQN's hard copy every 1,000 decisions, 31. (r): the
  # default reading's LSTM-DQN and LSTM-DQN-HER with tau applied once per gradient step
  # (`target_update_interval: 200`, every 25 env steps: a time constant of 200 gradient
  # steps, 40,000 decisions); (s), when time allows: DQN and Dueling DQN the same way
  # (`target_update_interval: 32`, every 4 env steps: 200 gradient steps, 6,400 decisions).
  # 3 seeds each, compared with the default rows (5 seeds each) on win % all, Welch
  # intervals. Rule, written with the round: the soft update once per gradient step joins
  # the default reading for every algorithm with tau < 1 if the interval of the difference
  # lies above 0 for at least two of the algorithms run and below 0 for none; otherwise
  # tau stays applied at every env step. Mechanism, read on the same runs: the within-run
  # standard deviation of win % over the scored checkpoints should fall and the value's
  # correlation with the discounted return (`bench probe head` against the expert) rise;
  # if the win rate rises without them, the account above is not why.
  combined_postures_easy_first_n8_seq20_energy_tau_per_update:
    description: combined_postures_easy_first_n8_seq20_energy with tau applied once per gradient step (target_update_interval 200 decisions; LSTM-DQN, LSTM-DQN-HER)
    algorithms: [lstm_dqn, lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      target_update_interval: 200
  combined_postures_easy_first_n8_energy_tau_per_update:
    description: combined_postures_easy_first_n8_energy with tau applied once per gradient step (target_update_interval 32 decisions; DQN, Dueling DQN)
    algorithms: [dqn, dueling_dqn]
    compared_with: [combined_postures_easy_first_n8_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      aircraft.energy.enabled: true
      target_update_interval: 32

  # ---- round 24, fixed after the growth table of the default reading's rows (reports/
  # ablations.md, "How win % grows with training") and before any of it ran. Against the
  # expert the win % of LSTM-DQN, DQN and Double DQN rises in every fifth of their 300,000
  # decisions (LSTM-DQN 2, 9, 28, 35, 42, and 61 [49, 72] at the last checkpoint; DQN 1, 13,
  # 19, 35, 40; Double DQN 1, 4, 18, 28, 35), while LSTM-DQN-HER's stays at 0-2 and Dueling
  # DQN's falls after 120,000. (u): the default reading's rows at 600,000 decisions, every
  # schedule the same in decisions (epsilon's decay over the first 15,000, the curricula's
  # stages), 3 seeds each of LSTM-DQN, LSTM-DQN-HER, DQN and Double DQN. Measured: win %
  # against the expert and win % all over the last 20 % of checkpoints (480,000-600,000)
  # against the default rows' (240,000-300,000), Welch intervals, and the growth table of
  # both rows. The report's Δ column compares the two at 300,000 (equal decisions), where
  # the same seeds and schedules should make them the same runs (Δ 0 for the seeds both
  # have): a check of that. No rule about the reading rests on round 24: it measures whether 300,000
  # decisions is where the learning stops, the done-when's "largest profile you can run".
  # Seeds 3-4 added while seeds 0-2 ran and before any result was read (DQN's 600,000
  # decisions took 6 minutes on 2 cores, not the hours planned for): 5 seeds, as the
  # default rows. Reported at 5 seeds (reading §9).
  combined_postures_easy_first_n8_seq20_energy_600k:
    description: combined_postures_easy_first_n8_seq20_energy trained to 600,000 decisions, every schedule the same in decisions (LSTM-DQN, LSTM-DQN-HER)
    algorithms: [lstm_dqn, lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 600000
      exploration_fraction: 0.025
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
  combined_postures_easy_first_n8_energy_600k:
    description: combined_postures_easy_first_n8_energy trained to 600,000 decisions, every schedule the same in decisions (DQN, Double DQN; Dueling DQN from round 25)
    algorithms: [dqn, ddqn, dueling_dqn]
    compared_with: [combined_postures_easy_first_n8_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 600000
      exploration_fraction: 0.025
      n_envs: 8
      aircraft.energy.enabled: true

  # ---- round 25, fixed after round 24's seeds 0-3 were read and before any of it ran. At
  # 600,000 decisions the win % of LSTM-DQN, Double DQN and DQN against the expert still
  # rises in every fifth (LSTM-DQN 6, 34, 41, 49, 64; Double DQN 3, 20, 35, 46, 57; DQN 7,
  # 28, 45, 44, 59) and LSTM-DQN is 1-11 points short of the done-when's 90 % against
  # `straight` and `random` from fig9a/b/c. (v): Dueling DQN, never trained past 300,000,
  # joins `_600k` (3 seeds; seeds 3-4 are `make ablations`'). (w): the same rows at 1,200,000
  # decisions, every schedule the same in decisions (epsilon over the first 15,000), a
  # checkpoint every 20,000 (60, as at 600,000, so the evaluation costs the same), 3 seeds of
  # LSTM-DQN, DQN and Double DQN. LSTM-DQN-HER is left out: its win % against the expert
  # stays at 0-5 in every fifth of 600,000 decisions, and its runs are the dearest. Measured:
  # win % against the expert and win % all over the last fifth of checkpoints
  # (960,000-1,200,000) against round 24's (480,000-600,000), Welch intervals; the growth table;
  # the posture report (reports/ablations_postures_round_25.md: final fifth of checkpoints from
  # fig9a/b/c against `straight`, `random`, the expert) against the done-when's bars. Check:
  # the same seeds' checkpoints at multiples of 20,000 up to 600,000 should score as round
  # 24's on the same CPU (`train_done.json: cpu`). No rule about the reading rests on round 25.
  # Reported in reading §9.
  # ---- round 27, fixed after round 26 and before it ran: LSTM-DQN-HER joins `_1200k`
  # (3 seeds), the done-when's own algorithm at the largest budget any algorithm has had. Its
  # win % against the expert stayed at 0-5 in every fifth of 600,000 decisions, so the
  # question is whether it starts to rise later, as Dueling DQN's did (9, 8, 33, 53, 63 % by
  # fifths). Measured as round 25: win % against the expert and win % all over the last fifth
  # against its `_600k` row (5 seeds), Welch intervals, the growth table and the posture
  # report (reports/ablations_postures_round_27.md, by the command in its header; `make
  # ablations` writes the whole group into round 25's). No rule about the reading rests on it.
  combined_postures_easy_first_n8_seq20_energy_1200k:
    description: combined_postures_easy_first_n8_seq20_energy trained to 1,200,000 decisions, every schedule the same in decisions, a checkpoint every 20,000 (LSTM-DQN; LSTM-DQN-HER from round 27)
    algorithms: [lstm_dqn, lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_600k]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 1200000
      checkpoint_every: 20000
      exploration_fraction: 0.0125
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
  # ---- round 26, fixed before it ran: Dueling DQN, the one feed-forward algorithm not yet
  # trained past 600,000 decisions, joins `_1200k` (3 seeds), so that the done-when's bars
  # (90 % against `straight` and `random` from fig9a/b/c) are measured at the largest budget
  # for every algorithm but LSTM-DQN-HER (its 1,200,000-decision runs, 35-55 min each on 2
  # cores going by its 600,000-decision ones, are left to a later round). Measured as
  # round 25: win % against the expert and win % all over the last fifth of checkpoints
  # against its `_600k` row (5 seeds), Welch intervals; the posture report against the bars (reports/ablations_postures_round_26.md,
  # by the command in its header; `make ablations` writes the whole group, Dueling DQN
  # included, into round 25's). No rule about the reading rests on round 26. Reported in
  # reading §9.
  combined_postures_easy_first_n8_energy_1200k:
    description: combined_postures_easy_first_n8_energy trained to 1,200,000 decisions, every schedule the same in decisions, a checkpoint every 20,000 (DQN, Double DQN; Dueling DQN from round 26)
    algorithms: [dqn, ddqn, dueling_dqn]
    compared_with: [combined_postures_easy_first_n8_energy_600k]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 1200000
      checkpoint_every: 20000
      exploration_fraction: 0.0125
      n_envs: 8
      aircraft.energy.enabled: true

  # ---- round 28, fixed after round 27 and before it ran: `straight` drawn in 3 training
  # rounds of 10 instead of 1 of 8 once the mixture starts (`mixture_weights: {straight: 3}`,
  # every other member weight 1), on the `_600k` rows of DQN, Double DQN, Dueling DQN and
  # LSTM-DQN (3 seeds each). LSTM-DQN-HER, which the head keeps from chasing `straight`
  # whatever it meets (round 18), was left out for its cost, then added (3 seeds, run after
  # the others, before any of their results was read) as a test of that prediction: it
  # counts in no rule below. From fig9c every learner falls
  # short of the done-when's 90 % against `straight` (at 600,000: 59-83 %, round 24's
  # posture report), and from 9c randomized the long stern chase of a target that flies
  # straight is met in one final-stage round in eight. The question: does meeting it more
  # often teach it, and at what cost against the expert? One weight, chosen before any run,
  # not tuned. Measured: the posture report against the bars
  # (reports/ablations_postures_round_28.md, by the command in its header) beside round 24's,
  # and the last fifth of fig9c's evaluations against the `_600k` rows (5 seeds), Welch:
  # win % against `straight`, against the expert and win % all. Rule, fixed now: the weight
  # joins the default reading if win % against `straight` rises with its interval above 0
  # for at least two of the four algorithms and no algorithm's win % against the expert or
  # win % all falls with its interval below 0; adopting it retrains the `large` profile, a
  # later round's work. Until then the default mixture stays uniform. Reported in reading §9.
  combined_postures_easy_first_n8_energy_600k_straight3:
    description: combined_postures_easy_first_n8_energy_600k with `straight` drawn in 3 of 10 mixture rounds (weight 3, every other member 1)
    algorithms: [dqn, ddqn, dueling_dqn]
    compared_with: [combined_postures_easy_first_n8_energy_600k]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      mixture_weights: {straight: 3}
      timesteps: 600000
      exploration_fraction: 0.025
      n_envs: 8
      aircraft.energy.enabled: true
  combined_postures_easy_first_n8_seq20_energy_600k_straight3:
    description: combined_postures_easy_first_n8_seq20_energy_600k with `straight` drawn in 3 of 10 mixture rounds (weight 3, every other member 1; LSTM-DQN, LSTM-DQN-HER)
    algorithms: [lstm_dqn, lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_600k]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      mixture_weights: {straight: 3}
      timesteps: 600000
      exploration_fraction: 0.025
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true

  # ---- round 29, fixed with round 28 and before any of its results was read; evaluation
  # only, no variant of its own. Against `straight` a checkpoint wins all or nothing, and
  # the 9c shortfall at 1,200,000 decisions is the checkpoints that lose every round (3-10
  # of 36 per algorithm, reading §9). SB3's target network is a Polyak average of the online
  # one (tau 0.005 per env step: a time constant of 200 env steps, 1,600 decisions at 8
  # envs); if the flips are the online network's noise, acting with the average should
  # flip less. Played: the posture report of every run whose final checkpoints are on disk
  # (round 28's runs and the `_1200k` Dueling DQN and LSTM-DQN-HER runs) with
  # `bench play --runs-report ... --act-with target`, beside the same checkpoints acting
  # with the online network (reports/ablations_postures_round_28.md, _26.md, _27.md):
  # reports/ablations_postures_round_29.md. Measured: per run, target minus online, win %
  # against `straight`, `random` and the expert from 9a, 9b and 9c; Student-t 95 % intervals
  # over the runs. Rule, fixed now: the target network becomes the acting network of every
  # evaluation (a later round re-evaluates the committed runs) if, pooled over the 15
  # feed-forward and LSTM-DQN runs, win % against `straight` from 9c rises with its interval
  # above 0 and no cell's pooled interval lies below 0. LSTM-DQN-HER's 6 runs are reported
  # apart and count in no rule. Reported in reading §9.

  # ---- round 30, fixed after round 29 and before any of it ran. Round 22 put the minimax
  # head's cost in the joint-action values themselves: each of the |U| x |V| = 49 outputs is
  # a separate linear unit, fitted only from the decisions where the opponent flew its
  # column, so a TD error teaches the game one entry at a time. (t): the default reading's
  # LSTM-DQN-HER and (u): round 18's LSTM-DQN with the head, each with the joint values
  # built as Q(s,u,v) = V(s) + A(s,u) + B(s,v) + P(s,u) R(s,v) (`joint_head: factored`,
  # `joint_rank: 1`, algos/policies/factored_joint.py; not the paper's method): still a
  # 7 x 7 game solved by Algorithm 2's maximin in acting and in the target (rank 1 holds
  # games with mixed equilibria, matching pennies among them), but every decision's error
  # moves every entry. Rank 1 is the smallest that keeps a game, chosen before any run, not
  # tuned. 5 seeds of (t), 3 of (u) (seeds 3-4 when time allows), compared on win % all
  # and against the expert (Welch) with the same algorithm's full-head row (the default
  # LSTM-DQN-HER; round 18's `_minimax`) and its row without the head (`_no_minimax`; the
  # default LSTM-DQN). Rule, fixed now: the factored head joins the default reading for the
  # minimax head if both factored rows beat their full-head rows on win % all (interval of
  # the difference above 0) and neither falls below its row without the head (interval
  # below 0); adopting it retrains the `large` profile, a later round's work. Otherwise the
  # default reading keeps the paper's 49 linear outputs. Mechanism, read by `bench probe
  # head` against `straight`: the action flown should be a best response to the target's
  # actual reply more often than round 18's 35-55 %.
  combined_postures_easy_first_n8_seq20_energy_factored:
    description: combined_postures_easy_first_n8_seq20_energy with the minimax head's joint values factored (state, own-action, reply and one interaction term; LSTM-DQN-HER; not the paper's method)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      joint_head: factored
      joint_rank: 1
  combined_postures_easy_first_n8_seq20_energy_minimax_factored:
    description: combined_postures_easy_first_n8_seq20_energy_minimax with the head's joint values factored (state, own-action, reply and one interaction term; LSTM-DQN; not the paper's method)
    algorithms: [lstm_dqn]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_minimax]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      minimax: true
      joint_head: factored
      joint_rank: 1

  # ---- round 31, fixed while round 30 trained, before any of its results. Rounds 16-17
  # found two costs in the paper's LSTM-DQN-HER that act together: same-episode relabelling
  # (hindsight bias; goals from anywhere in the buffer remove it, +31 points against the
  # expert without the head) and the head (with buffer goals it still costs 30 points). If
  # round 30's factored head removes the second, the paper's method with both fixes is
  # (v): LSTM-DQN-HER with buffer goals (`buffer_goal_fraction: 1`) and the factored head
  # (`joint_head: factored`, `joint_rank: 1`), 5 seeds, run after round 30's 8 runs (in place
  # of round 30's LSTM-DQN seeds 3-4), compared on win % all and against the expert (Welch)
  # with `_buffer_goals` (full head, round 17) and `_no_minimax_buffer_goals` (no head,
  # round 16). No rule rests on round 31 alone: it reads round 30's rule on the learner that
  # has no hindsight bias; `buffer_goal_fraction` stays 0 in the default reading (round 17's
  # rule), so adopting this pair would need round 30's rule and a reading change of its
  # own, a later round's work.
  combined_postures_easy_first_n8_seq20_energy_buffer_goals_factored:
    description: combined_postures_easy_first_n8_seq20_energy_buffer_goals with the minimax head's joint values factored (LSTM-DQN-HER; not the paper's method)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_buffer_goals]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      buffer_goal_fraction: 1.0
      joint_head: factored
      joint_rank: 1

  # ---- round 32, fixed after round 31 and before any of it ran. Round 30's factored head
  # left the minimax head's cost in place with the per-column fitting removed. What remains
  # between a factored learner and the same learner without the head is the game itself:
  # the maximin it acts by and the worst case over the opponent's replies its target
  # bootstraps from. At `joint_rank: 0` the game is additive, Q(s,u,v) = V(s) + A(s,u) +
  # B(s,v) with A and B mean-zero: its maximin is pure (the own action argmax_u A, chosen
  # without regard to the reply, as the learner without the head chooses) and its value is
  # V + max_u A + min_v B, so the target differs from the head-free learner's by min_v
  # B(s',v) <= 0, the bootstrapped worst reply, and by fitting the reply's share of each
  # return apart (B). (w): the default reading's LSTM-DQN-HER and (x): round 18's LSTM-DQN
  # with the head, each at `joint_head: factored`, `joint_rank: 0`, 5 seeds, compared on
  # win % all, against `straight` and against the expert (Welch) with the same algorithm's
  # row without the head (`_no_minimax`; the default LSTM-DQN) and round 30's rank 1
  # (`_factored`, `_minimax_factored`). Diagnostic only: rank 0 is chosen after round 30's
  # results, so no rule adopts it. Reading, fixed now: if both rank-0 rows fall below their
  # rows without the head on win % all (interval below 0), the worst-case target carries
  # the head's cost (the interaction terms are gone, the reply terms and their min remain);
  # if neither falls below them and both beat their rank-1 rows (interval above 0), the
  # cost lies in the game's interaction (the mixed maximin against a fixed opponent);
  # anything else is read as not separated at 5 seeds. Mechanism, read by `bench probe
  # head` against `straight`: return - V (how far the value the target bootstraps from
  # lies above or below what the round went on to pay) beside round 30's rows.
  combined_postures_easy_first_n8_seq20_energy_factored_rank0:
    description: combined_postures_easy_first_n8_seq20_energy with the minimax head's joint values additive (state, own-action and reply terms, no interaction; LSTM-DQN-HER; not the paper's method)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_no_minimax, combined_postures_easy_first_n8_seq20_energy_factored]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      joint_head: factored
      joint_rank: 0
  combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0:
    description: combined_postures_easy_first_n8_seq20_energy_minimax with the head's joint values additive (state, own-action and reply terms, no interaction; LSTM-DQN; not the paper's method)
    algorithms: [lstm_dqn]
    compared_with: [combined_postures_easy_first_n8_seq20_energy, combined_postures_easy_first_n8_seq20_energy_minimax_factored]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      minimax: true
      joint_head: factored
      joint_rank: 0

  # ---- round 33, fixed after round 32's results and before any of it ran. At rank 0 both
  # learners act as the head-free learner acts (argmax_u A, whatever the reply) and still
  # win no round against `straight` (round 32: -23 [-40, -6] and -34 [-60, -8] points against
  # their rows without the head), so what loses the chase lies in how the additive game is
  # trained: the target's worst reply min_v B(s', v), or the reply terms B themselves. (y):
  # round 32's LSTM-DQN-HER and (z): its LSTM-DQN, each bootstrapping instead from the
  # expected reply under a learned opponent model (`opponent_model: true`, round 22's: the
  # target max_u sum_v p(v|s') Q(s',u,v) = V + max_u A + sum_v p(v|s') B(s',v), the model
  # fitted by cross-entropy on the reply flown); acting is unchanged (the best response to
  # the model is argmax_u A at rank 0). 5 seeds each, compared on win % against `straight`
  # and win % all (Welch) with round 32's rank-0 rows and the rows without the head.
  # Diagnostic only, no rule adopts it. Reading, fixed now: if both rows beat their round-32
  # rows against `straight` (interval above 0), the bootstrapped worst case is what loses
  # the chase; if neither does and both stay below their rows without the head (interval
  # below 0), the reply terms' fitting is, whatever the target; anything else is read as not
  # separated at 5 seeds.
  combined_postures_easy_first_n8_seq20_energy_factored_rank0_opponent_model:
    description: combined_postures_easy_first_n8_seq20_energy_factored_rank0 bootstrapping from the expected reply under a learned opponent model instead of the worst one (LSTM-DQN-HER; not the paper's method)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_factored_rank0, combined_postures_easy_first_n8_seq20_energy_no_minimax]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      joint_head: factored
      joint_rank: 0
      opponent_model: true
  combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0_opponent_model:
    description: combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0 bootstrapping from the expected reply under a learned opponent model instead of the worst one (LSTM-DQN; not the paper's method)
    algorithms: [lstm_dqn]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0, combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      minimax: true
      joint_head: factored
      joint_rank: 0
      opponent_model: true

  # ---- round 34, fixed after round 33's results and before any of it ran. Rounds 32 and 33
  # left two things between the additive game (rank 0, acting as the head-free learner
  # acts) and the learner without the head, and either may be what loses the chase of
  # `straight`: the reply terms B(s,v), fitted from the reply flown, and the target's
  # choice of reply (the worst one in round 32, the expected one under a learned model and
  # its cross-entropy on the shared features in round 33). Two rows of LSTM-DQN-HER, 5
  # seeds each, split them. (α) `_factored_rank0_uniform`: round 32's game bootstrapping
  # from a uniformly random reply (`uniform_reply: true`: max_u mean_v Q(s',u,v) = V + max_u
  # A, B being mean-zero), no model and no cross-entropy, so its target has the head-free
  # learner's form and only the fitting of B remains. (β) `_no_minimax_opponent_model`:
  # the learner without the head (`_no_minimax`) with round 22's opponent model added as an
  # auxiliary task only (`opponent_model: true`, `minimax: false`: the cross-entropy on the
  # reply flown joins the TD loss on the same network; acting and targets are unchanged),
  # so only the cross-entropy remains. Compared on win % against `straight` (Welch, per
  # seed over the final fifth), and reported on win % all and against the expert. Diagnostic
  # only, no rule adopts it. Reading, fixed now: if (α) beats round 32's rank-0 row against
  # `straight` (interval above 0), the worst-case target lost round 32's chase, not B; if
  # (α) stays below `_no_minimax` there (interval below 0), fitting B loses the chase
  # whatever the target. If (β) falls below `_no_minimax` against `straight` (interval below
  # 0), the opponent model's cross-entropy costs the chase by itself (round 33's row had
  # it). Anything else is read as not separated at 5 seeds. Mechanism: `bench probe head`
  # against `straight` for both (β probed as a run without the head).
  combined_postures_easy_first_n8_seq20_energy_factored_rank0_uniform:
    description: combined_postures_easy_first_n8_seq20_energy_factored_rank0 bootstrapping from a uniformly random reply instead of the worst one (LSTM-DQN-HER; not the paper's method)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_factored_rank0, combined_postures_easy_first_n8_seq20_energy_no_minimax]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      joint_head: factored
      joint_rank: 0
      uniform_reply: true
  combined_postures_easy_first_n8_seq20_energy_no_minimax_opponent_model:
    description: combined_postures_easy_first_n8_seq20_energy_no_minimax with a learned opponent model as an auxiliary loss only (LSTM-DQN-HER; not the paper's method)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_no_minimax]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      minimax: false
      opponent_model: true

  # ---- round 35, fixed with round 34 and before either ran: round 34's two rows on LSTM-DQN
  # (round 18's learner with the head, and the default LSTM-DQN), as rounds 32-33 ran each
  # question on both recurrent learners. (α') `_minimax_factored_rank0_uniform`: round 32's
  # LSTM-DQN game bootstrapping from a uniformly random reply; (β')
  # `_seq20_energy_opponent_model_auxiliary`: the default LSTM-DQN with the opponent
  # model's cross-entropy as an auxiliary loss only. 5 seeds each; the comparisons and the
  # reading are round 34's with LSTM-DQN's rows (`_minimax_factored_rank0` for round 32,
  # the default `combined_postures_easy_first_n8_seq20_energy` for the learner without the
  # head). A question counts as answered for the game when both learners read the same.
  combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0_uniform:
    description: combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0 bootstrapping from a uniformly random reply instead of the worst one (LSTM-DQN; not the paper's method)
    algorithms: [lstm_dqn]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0, combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      minimax: true
      joint_head: factored
      joint_rank: 0
      uniform_reply: true
  combined_postures_easy_first_n8_seq20_energy_opponent_model_auxiliary:
    description: combined_postures_easy_first_n8_seq20_energy with a learned opponent model as an auxiliary loss only (LSTM-DQN; not the paper's method)
    algorithms: [lstm_dqn]
    compared_with: [combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      opponent_model: true

  # ---- round 36, fixed after rounds 34-35's results and before it ran. Rounds 34-35 point
  # (by no rule) to the worst reply bootstrapped into the target as what loses the chase of
  # `straight` in the additive game. This row asks it of the paper's own head: the default
  # reading's LSTM-DQN-HER (49 linear outputs, relabelled goals) bootstrapping from and
  # acting on a uniformly random reply (`uniform_reply: true`, max_u mean_v Q(s',u,v))
  # instead of the maximin. 3 seeds (0-2; what was left of the session), compared on win %
  # against `straight` (Welch) with the default (`combined_postures_easy_first_n8_seq20_energy`,
  # the maximin) and `_no_minimax`, and reported on win % all and against the expert.
  # Diagnostic only, no rule adopts it. Reading, fixed now: if it beats the default against
  # `straight` (interval above 0), the worst-case target costs the paper's head its chase
  # too; if it stays below `_no_minimax` there (interval below 0), the full head keeps a
  # cost the target does not explain (round 22's: each output fitted only where its column
  # is flown, so the mean over replies averages unfitted outputs); anything else is read as
  # not separated at 3 seeds.
  combined_postures_easy_first_n8_seq20_energy_uniform:
    description: combined_postures_easy_first_n8_seq20_energy with the paper's head acting and bootstrapping as the best response to a uniformly random reply instead of the maximin (LSTM-DQN-HER; not the paper's method)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy, combined_postures_easy_first_n8_seq20_energy_no_minimax]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      uniform_reply: true

  # ---- round 37, fixed after round 36's results and before it ran: no new row, seeds 5-9
  # of rounds 32 and 34-35's additive game on both recurrent learners, so that round 34-35's
  # question (α) is read at 10 seeds a row. Rows: `_factored_rank0` against
  # `_factored_rank0_uniform` (LSTM-DQN-HER), `_minimax_factored_rank0` against
  # `_minimax_factored_rank0_uniform` (LSTM-DQN); the worst reply against a uniformly random
  # one in the target, all else equal. Compared on win % against `straight` (Welch, per seed
  # over the final fifth, seeds 0-9), and reported on win % all and against the expert.
  # Diagnostic only, no rule adopts it. Reading, fixed now: if the uniform row beats the
  # worst-case row on both learners (both intervals above 0), the worst-case target is what
  # costs the additive game its chase of `straight`; if on one learner only, it is read for
  # that learner; if on neither, it is not separated at 10 seeds, and rounds 34-35's point
  # estimates stand as leads only. The rows without the head keep 5 seeds; no comparison
  # with them is read by this round.

  # ---- round 38, fixed after round 37's results and before it ran. Round 35 found the
  # opponent model's cross-entropy on the shared features, alone, costing the default
  # LSTM-DQN 40 points against the expert (`_opponent_model_auxiliary`), which confounds
  # round 22's reading of the head. Before round 22's head can be re-read with the term
  # weighted down, this row asks whether the weight removes the cost:
  # `_opponent_model_auxiliary` with the cross-entropy at a tenth (`opponent_model_weight:
  # 0.1`), LSTM-DQN, 3 seeds (0-2). Compared on win % against the expert and win % all (Welch, per seed over
  # the final fifth) with `_opponent_model_auxiliary` (weight 1) and the default
  # (`combined_postures_easy_first_n8_seq20_energy`). Diagnostic only, no rule adopts it.
  # Reading, fixed now: if it beats `_opponent_model_auxiliary` against the expert
  # (interval above 0), the cost scales with the term's weight and round 22's head is to be
  # re-read at this weight; if it stays below the default there (interval below 0), even a
  # tenth of the term costs the game against the expert; anything else is read as not
  # separated at 3 seeds.
  combined_postures_easy_first_n8_seq20_energy_opponent_model_auxiliary_tenth:
    description: combined_postures_easy_first_n8_seq20_energy_opponent_model_auxiliary with the opponent model's cross-entropy weighted by 0.1 (LSTM-DQN; not the paper's method)
    algorithms: [lstm_dqn]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_opponent_model_auxiliary, combined_postures_easy_first_n8_seq20_energy]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      opponent_model: true
      opponent_model_weight: 0.1

  # ---- round 39, fixed after round 38's results and before it ran. (a) Seeds 3-4 of
  # round 38's `_opponent_model_auxiliary_tenth` (LSTM-DQN, 5 seeds), compared as round 38
  # was. (b) Round 22's LSTM-DQN head with the opponent model's cross-entropy at a tenth
  # (`_minimax_opponent_model_tenth`, `opponent_model_weight: 0.1`), 5 seeds (0-4): round
  # 22's reading re-asked with the term that confounds it weighted down. Compared on win %
  # all and against the expert (Welch, per seed over the final fifth) with round 18's
  # maximin row (`_minimax`) and the default LSTM-DQN without the head
  # (`combined_postures_easy_first_n8_seq20_energy`), and reported against round 22's row at
  # full weight (`_minimax_opponent_model`). (c) Seeds 3-4 of round 36's `_uniform`
  # (LSTM-DQN-HER, 5 seeds), compared as round 36 was. Diagnostic only, no rule adopts any
  # of it. Readings, fixed now: (a) as round 38's, at 5 seeds. (b) If it beats `_minimax`
  # on both measures (intervals above 0) and falls below the default on neither (no
  # interval below 0), the cost of round 18's head is its maximin; if both intervals
  # against `_minimax` span 0, the cost lies in the joint-action values, now without the
  # confound if (a) finds the tenth costing nothing against the default (no interval below
  # 0 there); anything else is undecided. (c) As round 36's, at 5 seeds.
  combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model_tenth:
    description: combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model with the opponent model's cross-entropy weighted by 0.1 (LSTM-DQN; not the paper's method)
    algorithms: [lstm_dqn]
    compared_with: [combined_postures_easy_first_n8_seq20_energy_minimax, combined_postures_easy_first_n8_seq20_energy, combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      minimax: true
      opponent_model: true
      opponent_model_weight: 0.1

  # ---- round 40, fixed with round 39 and before any of its results: round 39's (b) on the
  # other recurrent learner, since round 22's reading joins both. Round 22's LSTM-DQN-HER
  # row (the paper's head acting and bootstrapping as the best response to the learned
  # opponent model) with the model's cross-entropy at a tenth (`_opponent_model_tenth`,
  # `opponent_model_weight: 0.1`), 5 seeds (0-4). Compared on win % all and against the
  # expert (Welch, per seed over the final fifth) with the default reading's LSTM-DQN-HER
  # (the maximin, `combined_postures_easy_first_n8_seq20_energy`) and its row without the
  # head (`_no_minimax`), and reported against round 22's row at full weight
  # (`_opponent_model`). Diagnostic only, no rule adopts it. Reading, fixed now: round 39's
  # (b) with this learner's rows; the head's cost is read for the game (round 22's
  # question) only where rounds 39 and 40 read the same.
  combined_postures_easy_first_n8_seq20_energy_opponent_model_tenth:
    description: combined_postures_easy_first_n8_seq20_energy_opponent_model with the opponent model's cross-entropy weighted by 0.1 (LSTM-DQN-HER; not the paper's method)
    algorithms: [lstm_dqn_her]
    compared_with: [combined_postures_easy_first_n8_seq20_energy, combined_postures_easy_first_n8_seq20_energy_no_minimax, combined_postures_easy_first_n8_seq20_energy_opponent_model]
    set:
      <<: *combined
      opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
      posture_curriculum: *postures
      timesteps: 300000
      exploration_fraction: 0.05
      n_envs: 8
      sequence_length: 20
      train_freq: 25
      aircraft.energy.enabled: true
      opponent_model: true
      opponent_model_weight: 0.1

  # ---- round 41, fixed after rounds 39-40's results and before it ran: no new row, seeds
  # 5-9 of round 39's `_minimax_opponent_model_tenth` (LSTM-DQN, 10 seeds). Round 39 left it
  # separated neither from round 18's maximin row nor from the default LSTM-DQN without the
  # head (5 seeds each). Compared on win % all and against the expert (Welch, per seed over
  # the final fifth, seeds 0-9 against the others' 0-4) with the same rows; its findings are
  # round 39's. Diagnostic only, no rule adopts it. Reading, fixed now: round 39's (b), at 10
  # seeds; in addition, if it falls below the default on either measure (interval below 0),
  # the joint-action values carry a cost of their own at this budget.
