# Fig. 10: every algorithm trained from the disadvantageous (9a) and advantageous (9b)
# postures against the expert; the figure is the mean normalised episodic return per
# training episode. Checkpoints play the expert too, so that Fig. 12 can pick the best one.
name: fig10
description: training curves from postures 9a and 9b (paper Fig. 10)
algorithms: [dqn, ddqn, dueling_dqn, lstm_dqn, lstm_dqn_her]
scenarios: [fig9a, fig9b]
training_opponent: expert
# INTERPRETATION: trained under the ablations' reading (paper_configs/readings.yaml, whose
# keys name the rows that justify them); `bench reproduce --reading paper` trains the
# paper-literal one, which REPORT.md puts beside it.
reading: default
timesteps: 300000               # docs/reading.md §9: ~1000 episodes of up to 300 decisions
checkpoint_every: 1000
evaluation:
  opponents: [expert]
  rounds: 100
  seed: 0
