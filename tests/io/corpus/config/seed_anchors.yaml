topics: {imu: /imu, lidar: /points}
init:
  p_G_I: [1.0, 2.0, 0.5]
  yaw_deg: 90
uwb:
  measurement: both
  anchors:
    - {id: 1, position: [0, 0, 2]}
    - id: 2
      position: [10, 0, 2]
extrinsics:
  T_I_L: {translation: [0.1, 0, 0.2], rpy_deg: [0, 0, 180], estimate: true}
  T_I_W: {quaternion_xyzw: [0, 0, 0, 1]}
degeneracy: {combine: and}
