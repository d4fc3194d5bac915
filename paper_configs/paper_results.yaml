# The paper's claims (docs/reading.md §9) as numbers, to set beside ours in REPORT.md.
# Values are read off the text and the figures of the paper; `source` says where.
win_rate_vs_expert:             # fraction of rounds won against the expert, posture 9c
  dqn: 0.40
  ddqn: 0.43
  dueling_dqn: 0.45
  lstm_dqn: 0.52
  lstm_dqn_her: 0.60
convergence_episode:
  fig11:                        # training episode at which the win curve settles
    dqn: 400
    ddqn: 300
    dueling_dqn: 300
    lstm_dqn: 180
    lstm_dqn_her: 150
  fig10:                        # "iteration" of convergence of the normalised return
    fig9a:
      lstm_dqn_her: 600
      lstm_dqn: 700
    fig9b:
      lstm_dqn_her: 250
      lstm_dqn: 300
hardware: one Intel i9-13900K CPU and one NVIDIA RTX 4080 GPU
source:
  win_rate_vs_expert: Section 5.3 text and Fig. 11 (mean win rate against the expert)
  convergence_episode.fig11: Fig. 11 and its discussion
  convergence_episode.fig10: Fig. 10 and its discussion (9a disadvantageous, 9b advantageous)
