# A 1.05 km drive at 1.2 m/s through a long roadway with two gentle bends; UWB only near the start; wheel-slip
# patches. The LiDAR uses a 0.8 deg azimuth step to keep the bag at ~3 GB.
name: long_tunnel
description: 1.05 km at 1.2 m/s, UWB only near the start, wheel-slip patches, two gentle bends
seed: 11
tunnel:
  segments:
    - {type: straight, length: 400.0}
    - {type: arc, radius: 150.0, angle_deg: 20.0}
    - {type: straight, length: 300.0, pipe: true}
    - {type: arc, radius: 150.0, angle_deg: -20.0}
    - {type: straight, length: 400.0, pipe: true}
  structure:
    - {segment: 0, s_begin: 0.0, s_end: 39.0, crosscuts: [26.0]}
    - {segment: 0, s_begin: 180.0, s_end: 200.0, arch_spacing: 2.0, cabinet_spacing: 0, niche_spacing: 0}
motion:
  speed: 1.2
  accel_time: 4.0
  travel: 1050.0
lidar:
  azimuth_step_deg: 0.8
wheel:
  slip_zones:
    - {d_begin: 300.0, d_end: 320.0, slip: 0.15}
    - {d_begin: 640.0, d_end: 650.0, slip: 0.30}
    - {d_begin: 900.0, d_end: 930.0, slip: -0.10}
