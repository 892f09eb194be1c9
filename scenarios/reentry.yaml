# UWB re-entry after a drift (issue 13): the paper's UWB cluster and structured stretch at the start (as in
# slip_tunnel), then a plain 450 m straight roadway with a second cluster of four anchors around x = 280 m (its own
# 21 m sphere, x = 259-301 m along the drive; the first cluster's geometry shifted: three on the roof, one low on the
# right wall; anchors 201 and 203 with range biases of +4 / -3 cm, which config.yaml states). Between them a +20 %
# wheel slip over d = 120-136 m (1 m ramps; d = distance driven, IMU x = 11.5 + d, so x = 131.5-147.5 m) in the
# plain roadway (LIW), which the wheel carries into the second zone as an along-axis error, and 30 m of steel sets
# (x = 221-251 m) just before the second sphere. The slip is > 70 m from any structure: the LiDAR sees the steel sets
# from x ~ 160 m on and the filter is in LIO from x ~ 186 m, where a slip would not drift. 340 m at 0.3 m/s, so that
# the drive ends ~30 m past the second sphere; 35 control points (every 10 m: 3 in the first zone, 4 in the second).
# The LiDAR uses a 0.8 deg azimuth step to keep the bag small.
name: reentry
description: 340 m at 0.3 m/s, UWB at the start and again at x = 259-301 m, a +20 % slip over 16 m between
seed: 13
control_points: 35
tunnel:
  segments:
    - {type: straight, length: 450.0, pipe: true}
  structure:
    - {segment: 0, s_begin: 0.0, s_end: 39.0, arch_spacing: 2.0, cabinet_spacing: 9.0, prop_spacing: 7.0,
       niche_spacing: 12.0, crosscuts: [26.0]}
    - {segment: 0, s_begin: 215.0, s_end: 245.0, arch_spacing: 2.0, cabinet_spacing: 0, prop_spacing: 0,
       niche_spacing: 0}
motion:
  speed: 0.3
  travel: 340.0
lidar:
  azimuth_step_deg: 0.8
wheel:
  slip_zones:
    - {d_begin: 120.0, d_end: 136.0, slip: 0.20, ramp: 1.0}
uwb:
  anchors:
    - {id: 100, position: [11.376, 1.694, 2.249]}
    - {id: 101, position: [16.678, 1.769, 2.247]}
    - {id: 102, position: [16.550, -1.453, 2.224]}
    - {id: 103, position: [11.510, -1.532, 0.115]}
  sphere_center: [13.963, 0.0, 2.249]
  sphere_radius: 21.0
  clusters:
    - center: [280.0, 0.0, 2.249]
      radius: 21.0
      anchors:
        - {id: 200, position: [277.420, 1.710, 2.251]}
        - {id: 201, position: [282.690, 1.752, 2.238], bias: 0.04}
        - {id: 202, position: [282.571, -1.468, 2.230]}
        - {id: 203, position: [277.533, -1.521, 0.121], bias: -0.03}
