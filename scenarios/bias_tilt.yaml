# The default layout with accelerometer biases of 2.5 mg on both horizontal axes (opposite signs): a tilt of about
# 2.5 mrad that gravity cannot tell from the bias while the robot stands still. The UWB inside coverage must pull z,
# the tilt and the bias to the truth. Flip the signs of accel_bias for the other case.
name: bias_tilt
description: default layout, accelerometer biases +2.5 / -2.5 mg on x / y
seed: 51
imu:
  accel_bias: [0.025, -0.025, 0.0]
prior:
  accel_bias_std: 0.003
