// The core's structs -> ROS1 or CDR message bytes, with the same field values as the ROS1 BagWriter gives its
// roscpp messages (bag_writer.cpp), and the message definitions an MCAP schema or a rosbag2 database carries.
// Internal to io/.
#pragma once

#include <cstdint>
#include <string>

#include "liuw/core/types.hpp"
#include "liuw/io/sensor_writer.hpp"
#include "wire.hpp"

namespace liuw::io::detail {

/// Nanoseconds of a message time, rounded (ros::Time(double) truncates, which makes round trips off by 1 ns);
/// a negative or non-finite time is a BagWriteError.
uint64_t stamp_ns(double t);

/// Message type names as ROS 2 spells them ("sensor_msgs/msg/Imu"), or ROS1 ("sensor_msgs/Imu") for Wire::kRos1.
std::string type_name(const std::string& ros1_name, Wire wire);
/// The ros2msg (or ROS1 .msg) text of a type liuw writes (either spelling of its name), nested types after it.
const std::string& definition_of(const std::string& type, Wire wire);
/// The ROS1 MD5 sum of livox_ros_driver/CustomMsg (the drivers' value; rosbag and rostopic check it).
const char* livox_ros1_md5();

/// The type name of the LiDAR message of `layout`.
std::string cloud_type(CloudLayout layout, Wire wire);

// Each encoder starts a new message in `w`.
void encode_cloud(WireWriter& w, const LidarScan& scan, CloudLayout layout, uint32_t seq, const std::string& frame);
void encode_imu(WireWriter& w, const ImuSample& imu, uint32_t seq, const std::string& frame);
void encode_odometry(WireWriter& w, const WheelSample& wheel, uint32_t seq, const std::string& frame,
                     const std::string& child_frame);
void encode_range(WireWriter& w, const UwbRange& range, uint32_t seq, const RangeLimits& limits);
void encode_point_stamped(WireWriter& w, const UwbPosition& position, uint32_t seq, const std::string& frame);

}  // namespace liuw::io::detail
