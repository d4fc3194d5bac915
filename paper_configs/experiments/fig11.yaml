# Fig. 11: every algorithm trained from posture 9c; a checkpoint every 1000 decisions plays
# 100 rounds (epsilon = 0) against each expert; panels a-e show wins per checkpoint.
name: fig11
description: wins per checkpoint against each expert, posture 9c (paper Fig. 11)
algorithms: [dqn, ddqn, dueling_dqn, lstm_dqn, lstm_dqn_her]
scenarios: [fig9c]
training_opponent: expert
# INTERPRETATION: trained under the ablations' reading (paper_configs/readings.yaml, whose
# keys name the rows that justify them); `bench reproduce --reading paper` trains the
# paper-literal one, which REPORT.md puts beside it.
reading: default
timesteps: 300000
checkpoint_every: 1000
evaluation:
  opponents: [expert, pursuit, evade, straight, random]
  rounds: 100
  seed: 0
