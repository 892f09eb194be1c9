// ROS1 messages -> plain structs. Non-finite values are DecodeErrors naming the message type and field,
// so that the bag reader can skip the message with a warning instead of feeding NaN to the filter.
#include "liuw/io/ros_convert.hpp"

#include <cmath>

#include "convert_common.hpp"

namespace liuw::io {
namespace {

using detail::check_finite;
using detail::parse_anchor_id;

template <class Vec>
Eigen::Vector3d vec3(const Vec& v, const char* type, const std::string& field) {
  check_finite(v.x, type, field + ".x");
  check_finite(v.y, type, field + ".y");
  check_finite(v.z, type, field + ".z");
  return {v.x, v.y, v.z};
}

WheelSample wheel_from_twist(double t, const geometry_msgs::Twist& twist, const char* type, const std::string& field) {
  WheelSample w;
  w.t = t;
  w.v_W = vec3(twist.linear, type, field + ".linear");
  check_finite(twist.angular.z, type, field + ".angular.z");
  w.yaw_rate = twist.angular.z;
  return w;
}

}  // namespace

ImuSample to_imu(const sensor_msgs::Imu& msg) {
  ImuSample s;
  s.t = msg.header.stamp.toSec();
  s.gyro = vec3(msg.angular_velocity, "sensor_msgs/Imu", "angular_velocity");
  s.accel = vec3(msg.linear_acceleration, "sensor_msgs/Imu", "linear_acceleration");
  return s;
}

WheelSample to_wheel(const nav_msgs::Odometry& msg) {
  // The twist of nav_msgs/Odometry is expressed in child_frame_id, the vehicle frame W.
  return wheel_from_twist(msg.header.stamp.toSec(), msg.twist.twist, "nav_msgs/Odometry", "twist.twist");
}

WheelSample to_wheel(const geometry_msgs::TwistStamped& msg) {
  return wheel_from_twist(msg.header.stamp.toSec(), msg.twist, "geometry_msgs/TwistStamped", "twist");
}

UwbRange to_uwb_range(const sensor_msgs::Range& msg) {
  UwbRange r;
  r.t = msg.header.stamp.toSec();
  r.anchor_id = parse_anchor_id(msg.header.frame_id);
  check_finite(msg.range, "sensor_msgs/Range", "range");
  if (msg.range < 0.0f) throw DecodeError("sensor_msgs/Range field 'range' is negative");
  r.range = msg.range;
  return r;
}

UwbPosition to_uwb_position(const geometry_msgs::PointStamped& msg) {
  UwbPosition p;
  p.t = msg.header.stamp.toSec();
  p.p_G_U = vec3(msg.point, "geometry_msgs/PointStamped", "point");
  return p;
}

PointCloud2View view_of(const sensor_msgs::PointCloud2& msg) {
  PointCloud2View v;
  v.stamp = msg.header.stamp.toSec();
  v.height = msg.height;
  v.width = msg.width;
  v.point_step = msg.point_step;
  v.row_step = msg.row_step;
  v.is_bigendian = msg.is_bigendian != 0;
  v.fields.reserve(msg.fields.size());
  for (const auto& f : msg.fields) v.fields.push_back({f.name, f.offset, f.datatype, f.count});
  v.data = msg.data.data();
  v.data_size = msg.data.size();
  return v;
}

LidarScan to_scan(const sensor_msgs::PointCloud2& msg, const LidarConfig& config) {
  return to_scan(view_of(msg), config);
}

LidarScan to_scan(const PointCloud2View& cloud, const LidarConfig& config) {
  return decode_pointcloud2(cloud, detail::decode_options_of(config));
}

}  // namespace liuw::io
