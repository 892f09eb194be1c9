# Degeneracy that comes and goes: a plain roadway (LiDAR degenerate along the axis: LIW), 40 m of steel sets (the
# arches constrain the axis again: LIO), plain again (LIW again); no UWB. The back wall at the start gives the first
# map its along-axis structure. A 0.8 deg azimuth step keeps the bag small.
name: alternating
description: plain, 40 m of steel sets, plain; no UWB (LIW entered, left and entered again)
seed: 31
tunnel:
  start: [0.0, 0.0, 0.0]
  segments:
    - {type: straight, length: 240.0, pipe: true}
  structure:
    - {segment: 0, s_begin: 100.0, s_end: 140.0, arch_spacing: 2.0, cabinet_spacing: 0, prop_spacing: 0,
       niche_spacing: 0}
motion:
  p_G_I: [5.0, 0.0, 0.971]
  speed: 0.6
  travel: 220.0
lidar:
  azimuth_step_deg: 0.8
uwb:
  enabled: false
