// ROS1 / CDR bytes -> plain structs. Field order follows the .msg files of sensor_msgs, nav_msgs and
// geometry_msgs (identical in ROS1 and ROS 2 apart from std_msgs/Header).
#include "msg_decode.hpp"

#include "convert_common.hpp"

namespace liuw::io::detail {
namespace {

Eigen::Vector3d read_vec3(WireReader& r, const char* type, const std::string& field) {
  const double x = r.read<double>("x"), y = r.read<double>("y"), z = r.read<double>("z");
  check_finite(x, type, field + ".x");
  check_finite(y, type, field + ".y");
  check_finite(z, type, field + ".z");
  return {x, y, z};
}

void skip_doubles(WireReader& r, size_t n, const char* field) {
  r.align(8, field);
  r.skip(8 * n, field);
}

/// geometry_msgs/Twist -> WheelSample (linear velocity and yaw rate), as ros_convert's wheel_from_twist.
WheelSample read_twist(WireReader& r, double t, const char* type, const std::string& field) {
  WheelSample w;
  w.t = t;
  w.v_W = read_vec3(r, type, field + ".linear");
  r.read<double>("angular.x");
  r.read<double>("angular.y");
  const double wz = r.read<double>("angular.z");
  check_finite(wz, type, field + ".angular.z");
  w.yaw_rate = wz;
  return w;
}

}  // namespace

ImuSample decode_imu(WireReader& r) {
  ImuSample s;
  s.t = r.read_header();
  skip_doubles(r, 4, "orientation");
  skip_doubles(r, 9, "orientation_covariance");
  s.gyro = read_vec3(r, "sensor_msgs/Imu", "angular_velocity");
  skip_doubles(r, 9, "angular_velocity_covariance");
  s.accel = read_vec3(r, "sensor_msgs/Imu", "linear_acceleration");
  skip_doubles(r, 9, "linear_acceleration_covariance");
  return s;
}

WheelSample decode_odometry(WireReader& r) {
  const double t = r.read_header();
  r.skip_string("child_frame_id");
  skip_doubles(r, 7, "pose.pose");
  skip_doubles(r, 36, "pose.covariance");
  WheelSample w = read_twist(r, t, "nav_msgs/Odometry", "twist.twist");
  skip_doubles(r, 36, "twist.covariance");
  return w;
}

WheelSample decode_twist_stamped(WireReader& r) {
  const double t = r.read_header();
  return read_twist(r, t, "geometry_msgs/TwistStamped", "twist");
}

UwbRange decode_range(WireReader& r) {
  UwbRange u;
  std::string frame;
  u.t = r.read_header(&frame);
  u.anchor_id = parse_anchor_id(frame);
  r.read<uint8_t>("radiation_type");
  r.read<float>("field_of_view");
  r.read<float>("min_range");
  r.read<float>("max_range");
  const float range = r.read<float>("range");
  check_finite(range, "sensor_msgs/Range", "range");
  if (range < 0.0f) throw DecodeError("sensor_msgs/Range field 'range' is negative");
  u.range = range;
  return u;
}

UwbPosition decode_point_stamped(WireReader& r) {
  UwbPosition p;
  p.t = r.read_header();
  p.p_G_U = read_vec3(r, "geometry_msgs/PointStamped", "point");
  return p;
}

void decode_pointcloud2_view(WireReader& r, PointCloud2View& v, std::string* frame_id) {
  v.stamp = r.read_header(frame_id);
  v.height = r.read<uint32_t>("height");
  v.width = r.read<uint32_t>("width");
  // A PointField takes at least 4 (name length) + 4 + 1 + 4 bytes.
  const uint32_t n = r.read_count("fields", 13);
  v.fields.resize(n);
  for (PointFieldView& f : v.fields) {
    f.name = r.read_string("fields.name");
    f.offset = r.read<uint32_t>("fields.offset");
    f.datatype = r.read<uint8_t>("fields.datatype");
    f.count = r.read<uint32_t>("fields.count");
  }
  v.is_bigendian = r.read_bool("is_bigendian");
  v.point_step = r.read<uint32_t>("point_step");
  v.row_step = r.read<uint32_t>("row_step");
  const uint32_t bytes = r.read_count("data", 1);
  v.data = r.take(bytes, "data");
  v.data_size = bytes;
  r.read_bool("is_dense");
}

}  // namespace liuw::io::detail
