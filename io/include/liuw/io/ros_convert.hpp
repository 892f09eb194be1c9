// ROS1 messages -> the core's plain structs. Shared by the bag reader and the ROS node.
#pragma once

#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/Range.h>

#include <optional>
#include <string>

#include "liuw/core/config.hpp"
#include "liuw/core/types.hpp"
#include "liuw/io/pointcloud2.hpp"

namespace liuw::io {

ImuSample to_imu(const sensor_msgs::Imu& msg);
WheelSample to_wheel(const nav_msgs::Odometry& msg);
WheelSample to_wheel(const geometry_msgs::TwistStamped& msg);
/// Anchor id parsed from header.frame_id "anchor_<id>" (or "<id>"); throws DecodeError naming the frame_id.
UwbRange to_uwb_range(const sensor_msgs::Range& msg);
UwbPosition to_uwb_position(const geometry_msgs::PointStamped& msg);
PointCloud2View view_of(const sensor_msgs::PointCloud2& msg);
/// The scan for the odometry: positions and times (decode options from the LiDAR config: time_policy,
/// scan_period); intensity and ring, which the core does not use, are not decoded (left 0).
LidarScan to_scan(const sensor_msgs::PointCloud2& msg, const LidarConfig& config);
LidarScan to_scan(const PointCloud2View& cloud, const LidarConfig& config);

}  // namespace liuw::io
