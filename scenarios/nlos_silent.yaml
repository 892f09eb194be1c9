# Heavy NLOS (15 % of the ranges +0.3 to +2 m) and a silent anchor (102 never answers), near the anchors.
name: nlos_silent
description: 15 % NLOS outliers and silent anchor 102, 60 m in the outer tunnel
seed: 3
motion:
  travel: 60.0
uwb:
  nlos_prob: 0.15
  silent: [102]
