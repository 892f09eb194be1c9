# A 45-degree bend followed by a 6 % climb, a counter-bend and a 3 % descent, at 0.5 m/s.
name: bend_grade
description: bend, 6 % climb, counter-bend, 3 % descent at 0.5 m/s
seed: 5
tunnel:
  segments:
    - {type: straight, length: 40.0}
    - {type: arc, radius: 25.0, angle_deg: 45.0}
    - {type: straight, length: 70.0, grade: 0.06}
    - {type: arc, radius: 30.0, angle_deg: -30.0}
    - {type: straight, length: 120.0, grade: -0.03}
  structure:
    - {segment: 0, s_begin: 0.0, s_end: 39.0, crosscuts: [26.0]}
    - {segment: 2, s_begin: 20.0, s_end: 50.0, arch_spacing: 3.0, cabinet_spacing: 0, niche_spacing: 0}
motion:
  speed: 0.5
  travel: 180.0
  turn_transition: 4.0
