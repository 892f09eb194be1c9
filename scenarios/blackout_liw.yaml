# A LiDAR blackout outside UWB coverage: the default layout, no LiDAR sweeps for 6 s at t = 100-106 s (structured
# outer tunnel, LIO before it). With no LiDAR the epoch counts as degenerate, so the wheel carries the motion (LIW).
name: blackout_liw
description: default layout, LiDAR blackout t = 100-106 s outside UWB coverage, 150 s
seed: 41
duration: 150.0
faults:
  lidar_blackout: [{t_begin: 100.0, t_end: 106.0}]
