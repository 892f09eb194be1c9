# Robustness: anchor 101 drops out (t = 20-40 s), every anchor drops out (t = 50-55 s), an NLOS burst with 60 %
# outliers (t = 60-70 s); default layout, 100 s of data.
name: fault_uwb
description: default layout, UWB anchor dropouts and an NLOS burst, 100 s
seed: 23
duration: 100.0
faults:
  uwb_dropout: [{t_begin: 20.0, t_end: 40.0, anchor: 101}, {t_begin: 50.0, t_end: 55.0, anchor: -1}]
  uwb_nlos_burst: [{t_begin: 60.0, t_end: 70.0, prob: 0.6}]
