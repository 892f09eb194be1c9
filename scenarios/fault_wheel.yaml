# Robustness: the wheels slip by +40 % (t = 300-310 s) and stick (speed reads 0 while moving, t = 350-355 s) in the
# plain inner tunnel of the default layout (LIW mode; plain from t = 288 s), 400 s of data.
name: fault_wheel
description: default layout, wheel slip t = 300-310 s and stuck wheel t = 350-355 s, 400 s
seed: 24
duration: 400.0
faults:
  wheel_slip: [{t_begin: 300.0, t_end: 310.0, slip: 0.4}]
  wheel_stuck: [{t_begin: 350.0, t_end: 355.0}]
