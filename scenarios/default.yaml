# The paper's field layout (what `liuw sim` runs without SCENARIO). Every key not given keeps the built-in default;
# this file spells out the important ones. Geometry (docs/simulator.md): back wall at x = 6 m; structure (steel sets
# every 2 m, cabinets, props, niches, a cross-cut at x = 32 m) from x = 6 to 45 m; a 90-degree left junction turn
# (R = 5 m) from x = 52 m; then a plain 250 m inner tunnel along +y with a pipe on its right wall.
name: default
description: Paper layout - LIU near the anchors, LIO in the structured outer tunnel, LIW in the plain inner tunnel
seed: 1
tunnel:
  width: 4.5
  height: 3.2
  start: [6.0, 0.0, 0.0]
  heading_deg: 0.0
  back_wall: true
  end_wall: true
  segments:
    - {type: straight, length: 46.0}
    - {type: arc, radius: 5.0, angle_deg: 90.0}
    - {type: straight, length: 250.0, pipe: true}
  structure:
    - {segment: 0, s_begin: 0.0, s_end: 39.0, arch_spacing: 2.0, cabinet_spacing: 9.0, prop_spacing: 7.0,
       niche_spacing: 12.0, crosscuts: [26.0]}
motion:
  p_G_I: [11.490, -0.019, 0.971]
  speed: 0.3
  still_start: 5.0
  still_end: 2.0
  accel_time: 3.0
  travel: 150.0
  roll_amp_deg: 0.6
  pitch_amp_deg: 0.5
  bump_wavelength: 3.7
lidar:
  layout: robosense
  rate: 10.0
  azimuth_step_deg: 0.4
  range_noise: 0.02
  dropout: 0.02
  dust_cap: 60.0
  extinction: 0.025
  extrinsic: {translation: [0.0, 0.0, 0.3], rpy_deg: [1.0, -1.5, 0.5]}
imu:
  rate: 200.0
  gyro_noise: 1.75e-4
  accel_noise: 5.9e-4
wheel:
  rate: 50.0
  scale_error: 0.02
  speed_noise: 0.01
  extrinsic: {translation: [-0.2, 0.0, -0.35], rpy_deg: [0.0, 0.0, 0.0]}
uwb:
  anchors:
    - {id: 100, position: [11.376, 1.694, 2.249]}
    - {id: 101, position: [16.678, 1.769, 2.247]}
    - {id: 102, position: [16.550, -1.453, 2.224]}
    - {id: 103, position: [11.510, -1.532, 0.115]}
  sphere_center: [13.963, 0.0, 2.249]
  sphere_radius: 21.0
  range_std: 0.04
  range_bias: 0.02
  nlos_prob: 0.02
  extrinsic: {translation: [0.0, 0.0, 0.5], rpy_deg: [0.0, 0.0, 0.0]}
