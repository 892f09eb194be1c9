# Wheel slip in the plain roadway (issue 18): the paper's UWB cluster and structured stretch at the start, then a
# plain 450 m straight roadway (LIW outside UWB). Two slip patches on the wet floor, each with 1 m ramps at both ends
# and more than 60 m from any structure: +20 % over d = 120-135 m and +12 % over d = 230-250 m (d = distance
# driven). 360 m at 0.3 m/s; the LiDAR uses a 0.8 deg azimuth step to keep the bag small.
name: slip_tunnel
description: 360 m at 0.3 m/s in a plain roadway, UWB at the start, slip +20 % over 15 m and +12 % over 20 m
seed: 18
tunnel:
  segments:
    - {type: straight, length: 450.0, pipe: true}
  structure:
    - {segment: 0, s_begin: 0.0, s_end: 39.0, arch_spacing: 2.0, cabinet_spacing: 9.0, prop_spacing: 7.0,
       niche_spacing: 12.0, crosscuts: [26.0]}
motion:
  speed: 0.3
  travel: 360.0
lidar:
  azimuth_step_deg: 0.8
wheel:
  slip_zones:
    - {d_begin: 120.0, d_end: 135.0, slip: 0.20, ramp: 1.0}
    - {d_begin: 230.0, d_end: 250.0, slip: 0.12, ramp: 1.0}
uwb:
  anchors:
    - {id: 100, position: [11.376, 1.694, 2.249]}
    - {id: 101, position: [16.678, 1.769, 2.247]}
    - {id: 102, position: [16.550, -1.453, 2.224]}
    - {id: 103, position: [11.510, -1.532, 0.115]}
  sphere_center: [13.963, 0.0, 2.249]
  sphere_radius: 21.0
