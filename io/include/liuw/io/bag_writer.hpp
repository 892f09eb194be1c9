// Writes the core's sensor structs into a ROS1 bag (librosbag-storage, no ROS master) with exactly the message
// layouts of the real drivers: RoboSense XYZIRT or Velodyne PointCloud2 or livox_ros_driver/CustomMsg,
// sensor_msgs/Imu, nav_msgs/Odometry, sensor_msgs/Range (one frame "anchor_<id>" per anchor) and
// geometry_msgs/PointStamped. The bag time of every message is its header stamp; the caller writes messages in
// time order. Only in builds with ROS1; open_writer() (sensor_writer.hpp) picks it for BagFormat::kRos1.
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "liuw/core/types.hpp"
#include "liuw/io/sensor_writer.hpp"

namespace liuw::io {

class BagWriter : public SensorWriter {
 public:
  /// Creates (overwrites) the bag; an unwritable path is a BagWriteError naming it. No compression.
  BagWriter(const std::string& path, const BagTopics& topics, CloudLayout layout, RangeLimits limits = {});
  ~BagWriter() override;
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// header.stamp = scan.t_start; point times are scan.t_start + dt (absolute for kRobosense, dt for kVelodyne).
  void write_scan(const LidarScan& scan) override;
  void write_imu(const ImuSample& imu) override;
  /// twist.linear.x = wheel.v_W.x(), twist.angular.z = wheel.yaw_rate; pose left at identity.
  void write_odom(const WheelSample& wheel) override;
  void write_uwb_range(const UwbRange& range) override;
  void write_uwb_position(const UwbPosition& position) override;
  /// The bag (receive) time of the messages written next; absent (the default): each message's header stamp. A
  /// recorder's clock need not be the sensors' (tests of sensor clocks that jump).
  void record_at(std::optional<double> t);
  /// Flushes and closes; also done by the destructor (which swallows errors).
  void close() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace liuw::io
