// Writes the core's sensor structs into a ROS1 bag (librosbag-storage, no ROS master) with exactly the message
// layouts of the real drivers: RoboSense XYZIRT or Velodyne PointCloud2, sensor_msgs/Imu, nav_msgs/Odometry,
// sensor_msgs/Range (one frame "anchor_<id>" per anchor) and geometry_msgs/PointStamped.
// The bag time of every message is its header stamp; the caller writes messages in time order.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "liuw/core/types.hpp"

namespace liuw::io {

class BagWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// PointCloud2 point layouts that the writer can produce.
enum class CloudLayout {
  kRobosense,  ///< rslidar_sdk XYZIRT: x,y,z,intensity f32 @0/4/8/12, ring u16 @16, timestamp f64 @18 (absolute s);
               ///< point_step 26 (packed)
  kVelodyne,   ///< velodyne_pointcloud packed: x,y,z,intensity f32, ring u16 @16, time f32 @18 (relative to the
               ///< header stamp); point_step 22
};

/// Topic and frame names used by the writer (defaults: the drivers' own).
struct BagTopics {
  std::string lidar = "/rslidar_points";
  std::string lidar_frame = "rslidar";
  std::string imu = "/imu/data";
  std::string imu_frame = "imu_link";
  std::string odom = "/odom";
  std::string odom_frame = "odom";
  std::string odom_child_frame = "base_link";
  std::string uwb_range = "/uwb/range";
  std::string uwb_position = "/uwb/position";
  std::string uwb_position_frame = "map";
};

/// Range limits written into each sensor_msgs/Range.
struct RangeLimits {
  float min_range = 0.1f;
  float max_range = 25.0f;
};

class BagWriter {
 public:
  /// Creates (overwrites) the bag; an unwritable path is a BagWriteError naming it. No compression.
  BagWriter(const std::string& path, const BagTopics& topics, CloudLayout layout, RangeLimits limits = {});
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// header.stamp = scan.t_start; point times are scan.t_start + dt (absolute for kRobosense, dt for kVelodyne).
  void write_scan(const LidarScan& scan);
  void write_imu(const ImuSample& imu);
  /// twist.linear.x = wheel.v_W.x(), twist.angular.z = wheel.yaw_rate; pose left at identity.
  void write_odom(const WheelSample& wheel);
  void write_uwb_range(const UwbRange& range);
  void write_uwb_position(const UwbPosition& position);
  /// Flushes and closes; also done by the destructor (which swallows errors).
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace liuw::io
