# Fig. 12: 3-D trajectories of the trained LSTM-DQN-HER agent from postures 9a and 9b.
# No runs of its own: it replays the best checkpoint (most wins against the expert) of
# Fig. 10's LSTM-DQN-HER runs, so asking for fig12 alone trains those runs.
name: fig12
description: trajectories of the best LSTM-DQN-HER checkpoint from postures 9a and 9b (paper Fig. 12)
uses:
  experiment: fig10
  algorithms: [lstm_dqn_her]
  scenarios: [fig9a, fig9b]
