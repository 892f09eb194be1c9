# Robustness: no LiDAR sweeps for 5 s while driving (t = 40-45 s), in the default layout, 120 s of data.
name: fault_lidar_blackout
description: default layout, LiDAR blackout t = 40-45 s, 120 s
seed: 21
duration: 120.0
faults:
  lidar_blackout: [{t_begin: 40.0, t_end: 45.0}]
