// Plain sensor structs: the only thing the core knows about sensors.
// The bag reader, the ROS node and the simulator all produce these and feed the same Pipeline API.
//
// Frame naming rule (docs/frames.md): T_A_B maps points from frame B to frame A; p_A_B is B's origin in A;
// R_A_B its rotation; v_G_I the velocity of I expressed in G. G = global (total-station) frame,
// I = IMU = body frame, L = LiDAR, U = UWB tag antenna, W = wheel-odometer (vehicle) frame.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace liuw {

/// One IMU sample in the IMU frame I. Times are seconds (ROS time as double).
struct ImuSample {
  double t = 0.0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< angular rate of I w.r.t. G in I [rad/s]
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< specific force in I [m/s^2] (+9.81 on z when level at rest)
};

/// One LiDAR return in the LiDAR frame L.
struct LidarPoint {
  Eigen::Vector3f p_L = Eigen::Vector3f::Zero();  ///< position in L [m]
  float intensity = 0.0f;
  float dt = 0.0f;      ///< firing time relative to LidarScan::t_start [s], >= 0
  uint16_t ring = 0;    ///< laser channel (0 when unknown)
};

/// One LiDAR sweep. t_end = t_start + max(dt) unless the decoder knows better.
struct LidarScan {
  double t_start = 0.0;
  double t_end = 0.0;
  std::vector<LidarPoint> points;
};

/// Wheel odometer velocity of the wheel-frame origin, expressed in W (x forward).
struct WheelSample {
  double t = 0.0;
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< measured velocity in W [m/s]; NHC: y, z are 0
  double yaw_rate = 0.0;                          ///< measured yaw rate [rad/s] (informational)
};

/// One UWB range between the tag (frame U origin) and an anchor surveyed in G.
struct UwbRange {
  double t = 0.0;
  int anchor_id = 0;
  double range = 0.0;  ///< [m]
};

/// UWB tag position in G (the paper's z_Up, eq. 5), e.g. from the UWB system's own trilateration.
struct UwbPosition {
  double t = 0.0;
  Eigen::Vector3d p_G_U = Eigen::Vector3d::Zero();
};

}  // namespace liuw
