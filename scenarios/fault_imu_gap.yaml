# Robustness: no IMU samples for 0.5 s at t = 30 s and for 0.2 s at t = 60 s, default layout, 90 s of data.
name: fault_imu_gap
description: default layout, IMU gaps t = 30-30.5 s and 60-60.2 s, 90 s
seed: 22
duration: 90.0
faults:
  imu_gap: [{t_begin: 30.0, t_end: 30.5}, {t_begin: 60.0, t_end: 60.2}]
