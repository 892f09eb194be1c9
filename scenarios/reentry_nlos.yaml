# reentry.yaml with 15 % NLOS outliers (+0.3..2 m) in the second UWB cluster only (its nlos_prob; the first keeps
# uwb.nlos_prob, 2 %). The same seed, and the NLOS draws are made for every range slot: the bag differs from
# reentry's only in the second zone's outliers (a superset of reentry's there) and the UWB positions solved from
# them. Everything else as in reentry.yaml (a full copy: scenario files have no include).
name: reentry_nlos
description: reentry with 15 % NLOS outliers in the second UWB cluster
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
      nlos_prob: 0.15
      anchors:
        - {id: 200, position: [277.420, 1.710, 2.251]}
        - {id: 201, position: [282.690, 1.752, 2.238], bias: 0.04}
        - {id: 202, position: [282.571, -1.468, 2.230]}
        - {id: 203, position: [277.533, -1.521, 0.121], bias: -0.03}
