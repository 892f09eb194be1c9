# liuw configuration; docs/config.md documents every key.
topics:
  imu: "/imu/data"
  lidar: "/rslidar_points"
  wheel: "/odom"
  uwb_range: "/uwb/range"
  uwb_position: "/uwb/position"
imu:
  gyro_noise: 0.002
  accel_noise: 0.02
  gyro_bias_rw: 2e-05
  accel_bias_rw: 0.0002
  gravity: 9.81
  max_gap: 0.5
init:
  stationary_time: 1.0
  max_accel_std: 0.2
  yaw_deg: 0.0
  pos_std: 0.01
  rot_std: 0.01
  yaw_std: 0.01
  vel_std: 0.01
  gyro_bias_std: 0.001
  accel_bias_std: 0.05
  gravity_std: 0.001
lidar:
  time_policy: "require"
  scan_period: 0.1
  blind: 0.5
  max_range: 100.0
  point_stride: 2
  voxel_size: 0.4
  noise_std: 0.03
  num_neighbors: 5
  max_neighbor_dist: 1.5
  plane_threshold: 0.1
  max_residual: 0.5
  deskew: true
  min_matches: 20
map:
  voxel_size: 1.0
  max_points_per_voxel: 20
  min_point_distance: 0.15
  local_radius: 100.0
  output_resolution: 0.2
iekf:
  max_iterations: 5
  convergence_eps: 0.0001
uwb:
  enabled: false
  measurement: "ranges"
  anchors: []
  range_std: 0.05
  range_bias: 0.0
  position_std: 0.1
  gate_chi2_range: 6.63
  gate_chi2_position: 11.34
  sphere_center: [0.0, 0.0, 0.0]
  sphere_radius: 21.0
  max_age: 0.2
wheel:
  enabled: true
  noise_std: [0.05, 0.02, 0.02]
  fuse_in: "always"
  estimate_scale: true
  scale_std: 0.05
  scale_rw: 0.0001
  min_speed_for_scale: 0.1
  max_age: 0.2
degeneracy:
  matrix: "BtB"
  normalization: "sqrt"
  combine: "or"
  threshold_p: 0.05
  threshold_r: 0.003
modes:
  sphere_margin: 0.5
  exit_ratio: 0.5
  min_scans: 3
pipeline:
  max_lidar_gap: 0.3
  buffer_window: 1.0
  threads: 1
extrinsics:
  T_I_L:
    translation: [0.0, 0.0, 0.0]
    quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
    estimate: false
    rot_std: 0.01
    pos_std: 0.01
  T_I_U:
    translation: [0.0, 0.0, 0.0]
    quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
    estimate: false
    rot_std: 0.01
    pos_std: 0.01
  T_I_W:
    translation: [0.0, 0.0, 0.0]
    quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
    estimate: false
    rot_std: 0.01
    pos_std: 0.01
