# Readings of the game: named sets of `--set` overrides (game rules, run keys and
# hyperparameters) that an experiment's runs are trained under. An experiment names its
# reading (`reading:` in its file; `paper` when absent) and `bench reproduce --reading NAME`
# replaces it for one invocation. Variants of an experiment and `--set` apply on top, in
# that order. A reading never sets the budget (timesteps, checkpoints, rounds): that is the
# profile's (profiles.yaml).
#
# `paper` is the paper-literal reading: the shipped scenario, aircraft and hyperparameter
# files as they are. `default` is the reading the ablations chose (reports/ablations.md,
# paper_configs/experiments/ablations.yaml); each of its keys below is an INTERPRETATION,
# marked with the ablation rows that justify it: the change of win % over every evaluation
# opponent from fig9c, 3 seeds, Student-t 95 % CIs; the `combined_without_*` rows (each key
# left out of the combination) are DQN's at 50,000 decisions.

paper:
  description: the paper-literal reading (the shipped scenario, aircraft and hyperparameter files)
  set: {}

default:
  description: >-
    the ablations' reading: round 6 (combined_postures_easy_first_n8) for every algorithm,
    with round 8's recurrent update (20-decision sequences, a gradient step per 200 decisions)
    and round 11's aircraft (lift limit and drag); every checkpoint acts with its target
    network (round 29)
  set:
    # INTERPRETATION: a checkpoint acts with its target network (SB3's Polyak average of the
    # online one, tau 0.005 per env step) wherever it plays: evaluation, posture reports,
    # kept agents. The paper does not say which network plays; SB3 predicts with the online
    # one. Round 29 (evaluation only: the final checkpoints of the `_energy_600k_straight3`,
    # `_seq20_energy_600k_straight3` and `_energy_1200k` rows, 15 runs without the head,
    # reports/ablations_postures_round_29.md): target minus online, win % against
    # straight +8 [+3, +14], +9 [+3, +14], +11 [+3, +18] points from fig9a, 9b, 9c,
    # against random +1 [+0, +1], +1 [+0, +2], +2 [+0, +4], against the expert
    # +7 [+3, +10], +6 [+1, +10], +8 [+2, +14]; every interval lies above 0, so by the rule
    # fixed with the round it acts. With the minimax head (6 LSTM-DQN-HER runs, the
    # `_seq20_energy_1200k` row among them) nothing moves: -0 [-1, +1] to +3 [-5, +11].
    # Training is the same either way.
    evaluation.network: target
    # INTERPRETATION (SPEC §4): own attitude, the signed line of sight and the opponent's
    # velocity in own axes. The 14 unsigned values cannot tell a target on the left from one
    # on the right. Row `combined_without_egocentric`: -12 [-36, +12] points of win % all.
    scenario.observation.kind: egocentric
    # INTERPRETATION (SPEC §6): r0 paid for each hit (Eq. 11 as a zone reward), not only at
    # the kill. Row `combined_without_per_hit`: -8 [-13, -4] (the interval excludes 0).
    scenario.reward.env_reading: per_hit
    # INTERPRETATION (SPEC §6): r_blood as the change of the health difference, not its level
    # (a level paid every decision makes a long draw worth more than a win).
    # Row `combined_without_blood_change`: -9 [-31, +14].
    scenario.reward.blood_reading: change
    # Round 21 (`_seq20_energy_shaping_tenth`, `_energy_shaping_tenth`: the angle, distance and
    # speed terms at a tenth, 3 seeds against these 5): win % all -38 [-46, -30] LSTM-DQN,
    # -41 [-67, -16] Double DQN, -11 [-16, -6] LSTM-DQN-HER (hits scored fall to 0.01-0.08
    # per round); every interval lies below 0, so by the rule fixed with the round the
    # shaping keeps its weight (`scenario.reward.shaping_scale` unset = 1).
    # Round 20 (`_seq20_energy_lr_decay`, `_energy_lr_decay`: the learning rate falling
    # linearly to 0 at the last decision, 5 seeds against these 5): win % all +11 [-8, +30]
    # DQN, -3 [-11, +5] Double DQN, +21 [-2, +43] Dueling DQN, -9 [-35, +17] LSTM-DQN,
    # +3 [-3, +9] LSTM-DQN-HER; no interval lies above 0, so by the rule fixed with the
    # round the learning rate stays constant (`learning_rate_final` unset).
    # INTERPRETATION: gamma 0.99 instead of Table 3's 0.9-0.95 (at 0.95 a crash 124 s away
    # costs 0.2 of r0). Row `combined_without_gamma_099`: -1 [-8, +6] (no measured effect;
    # kept with the reading it was measured in).
    gamma: 0.99
    # INTERPRETATION: rounds end as "disengaged" beyond 30 km instead of 10 km, so that
    # running away is not an exit from the shaping. Row `combined_without_escape_30km`:
    # -6 [-18, +5].
    scenario.escape_range_m: 30000.0
    # INTERPRETATION: training rounds start from postures randomized around the figure's own
    # (evaluation always plays the posture itself). Row `combined_without_randomized`:
    # -5 [-18, +8] (2 seeds).
    scenario.randomize: {enabled: true, position_m: 2000.0, altitude_m: 500.0, heading_deg: 180.0, speed_mps: 50.0}
    # INTERPRETATION: the training opponent goes from `straight` to `random` to the mixture
    # of every opponent (the expert included) at 10,000 and 25,000 decisions; and the
    # training postures from the target's tail at 800 m, to offsets up to 1.5 km and 90 deg,
    # to the figure's own posture (randomized) at 25,000 decisions. Row
    # `combined_postures_easy_first` against `combined_postures`: +18 [-15, +51] (DQN),
    # +18 [+6, +30] (LSTM-DQN-HER); `combined` against `paper` (every key above at once):
    # +20 [+18, +23] (DQN).
    # Round 15 (`_energy_expert_last`, `_seq20_energy_expert_last`: the expert alone from
    # 150,000 decisions, 3 seeds against these 5): Double DQN -35 [-70, -1], no algorithm's
    # interval above 0, so by the rule fixed with the round the mixture stays. Against
    # `straight` the expert stage costs DQN 45 [5, 85] and Double DQN 76 [29, 122] points
    # (Welch, unclipped); against the expert no algorithm moves (LSTM-DQN +8 [-6, +23],
    # LSTM-DQN-HER +1 [-2, +4]).
    # Round 28 (`_600k_straight3`: `straight` in 3 of 10 mixture rounds, 3 seeds against the
    # `_600k` rows' 5): win % against `straight` from fig9c +27 [-14, +68] DQN, +9 [-20, +38]
    # Double DQN, +1 [-51, +53] Dueling DQN, +2 [-39, +44] LSTM-DQN; no interval lies above
    # 0, so by the rule fixed with the round the mixture stays uniform (`mixture_weights`
    # unset). Against the expert: -8 [-21, +5], +8 [-25, +41], -7 [-45, +31], -11 [-25, +2].
    opponent_curriculum: [[0, straight], [10000, random], [25000, mixture]]
    posture_curriculum:
      - [0, {red.position_xyz_m: [0.0, 0.0, -6000.0], red.heading_deg: 0.0, blue.position_xyz_m: [800.0, 0.0, -6000.0], blue.heading_deg: 0.0, randomize: {enabled: true, position_m: 300.0, altitude_m: 100.0, heading_deg: 30.0, speed_mps: 30.0}}]
      - [10000, {red.position_xyz_m: [0.0, 0.0, -6000.0], red.heading_deg: 0.0, blue.position_xyz_m: [1000.0, 0.0, -6000.0], blue.heading_deg: 0.0, randomize: {enabled: true, position_m: 1500.0, altitude_m: 300.0, heading_deg: 90.0, speed_mps: 50.0}}]
      - [25000, {}]
    # INTERPRETATION: 8 training rounds at once (SB3's train_freq then counts 8 decisions per
    # unit: a feed-forward gradient step per 32 decisions), as round 6 trained. Row
    # `combined_postures_easy_first_n8` against `_long` (both at 150,000): +15 [-39, +68]
    # (DQN); the best feed-forward reading measured (DDQN 57 [49, 66] win % all at 300,000).
    n_envs: 8
    # INTERPRETATION: epsilon decays over Table 3's 30 % of the run, but over no more than
    # the first 15,000 decisions: the schedule of every row the reading rests on, round 6's
    # 30 % of 50,000 and, from round 5's `combined_postures_easy_first_long` on, the same
    # 15,000 at 150,000 to 1,200,000 decisions (`exploration_fraction` 0.1 to 0.0125). Runs of 50,000
    # decisions or fewer keep Table 3's fraction; a 300,000-decision run (the `large` and
    # `paper` profiles) explores as the rows it cites, not over 90,000. Row
    # `combined_postures_easy_first_fast_eps` (5,000 decisions) against
    # `combined_postures_easy_first`: +0 [-38, +39]; no longer decay was measured.
    exploration_max_decisions: 15000
    # INTERPRETATION (SPEC §2, energy): the lift limit (n_z max falls with speed below the
    # corner speed) and drag (induced drag bleeds speed in hard turns), for both aircraft and
    # so for every opponent too. Without them a 9 g turn at the 80 m/s floor has a 73 m
    # radius and the expert wins by slowing down. Row `_energy` against round 6 (both at
    # 300,000): +18 [+11, +26] Double DQN (36 [12, 59] win % against the expert, from 1),
    # +5 [-42, +51] DQN; row `_seq20_energy` against `_seq20_long`: -3 [-16, +10]
    # LSTM-DQN-HER. Adopted by the rule fixed with round 11 (ablations.yaml): one row moves
    # up and none moves down. Round 12 measured the other two (no rule rests on them):
    # `_energy` Dueling DQN -5 [-41, +30] against round 6, `_seq20_energy` LSTM-DQN
    # +21 [+5, +36] against `_seq20_long` (48 [24, 73] win % against the expert).
    aircraft.energy.enabled: true
  algorithms:
    # INTERPRETATION: Table 3's one-env frequency of the recurrent gradient step (one per 200
    # decisions: train_freq 25 at 8 envs) on 20-decision sequences instead of 100. Rows
    # `combined_postures_easy_first_n8_seq20` (+25 [+12, +38] LSTM-DQN, +19 [+12, +26]
    # LSTM-DQN-HER at 150,000 decisions) and `_seq20_long` (at 300,000: +26 [+13, +40]
    # LSTM-DQN-HER, +12 [-2, +26] LSTM-DQN), both against round 6.
    # Round 12 (ablations.yaml), on top of round 11's aircraft, against `_seq20_energy` at
    # 300,000 decisions, LSTM-DQN-HER: a gradient step per 48 decisions (`_seq20_energy_tf6`)
    # +5 [-7, +18] and the stored initial state (`_seq20_energy_stored`) +8 [-3, +18]. Neither
    # interval lies above 0, so by the rule fixed with the round neither joins this reading.
    # Round 14 added seeds 3 and 4 to `_seq20_energy`; against its 5 seeds the stored state's
    # 3 seeds give +6 [+0, +11] (tf6 +3 [-9, +15]). The rule was fixed for 3 seeds each and
    # is not re-applied on seeds added for another round: `_stored` at seeds 3 and 4 is the
    # confirmation it needs. Round 15 ran it: at 5 seeds each the stored state gives
    # +4 [-1, +10] (against the expert -0.2 [-1.4, +1.0]), so the initial state stays zero.
    # Rounds 16-17, LSTM-DQN-HER's relabelling (`buffer_goal_fraction`, unset = 0: every
    # relabelled goal from later in the same round). Without the head, goals from anywhere
    # in the buffer (`_no_minimax_buffer_goals`) win +31 [+14, +48] points against the expert
    # over same-round goals: their cost is hindsight (docs/reading.md §9). The paper's
    # half-and-half (`_paper_goals`) moves win % all by -4 [-17, +8] and buffer goals alone
    # with the head (`_buffer_goals`) by +1 [-6, +7]; neither interval lies above 0, so by
    # the rules fixed with the rounds the relabelling stays as it is.
    # Round 19, the paper's squared TD loss (`_seq20_energy_mse`, `loss: mse`, 5 seeds
    # each): win % all -32 [-47, -17] LSTM-DQN, -12 [-29, +4] LSTM-DQN-HER (no hits scored,
    # rounds drawn); LSTM-DQN-HER's interval does not lie above 0, so by the rule fixed with
    # the round the recurrent rows keep SB3's Huber loss (the `loss` key unset); Double DQN
    # with it (`_energy_mse`) -15 [-27, -4], so it keeps Huber too.
    # Round 23, tau applied once per gradient step instead of at every env step
    # (`_seq20_energy_tau_per_update`, `target_update_interval: 200`: a target time
    # constant of 200 gradient steps instead of 8.5; 3 seeds against these 5): win % all
    # -20 [-30, -10] LSTM-DQN (4 % against the expert from 42), -9 [-19, +0] LSTM-DQN-HER.
    # One interval lies below 0, so by the rule fixed with the round tau stays applied at
    # every env step (`target_update_interval` 1 from hyperparams.yaml's defaults); the
    # feed-forward part of the round (`_energy_tau_per_update`) could not change that and
    # did not run.
    lstm_dqn: {sequence_length: 20, train_freq: 25}
    lstm_dqn_her: {sequence_length: 20, train_freq: 25}
