#include "messages.hpp"

#include <sensor_msgs/PointField.h>

#include <cstring>
#include <sstream>

namespace liuw::ros_node {
namespace {

std_msgs::Header header(double t, const std::string& frame) {
  std_msgs::Header h;
  h.stamp = ros::Time(t);
  h.frame_id = frame;
  return h;
}

geometry_msgs::Pose to_pose(const EpochResult& result) {
  geometry_msgs::Pose pose;
  pose.position.x = result.p_G_I.x();
  pose.position.y = result.p_G_I.y();
  pose.position.z = result.p_G_I.z();
  const Eigen::Quaterniond q_G_I = result.q_G_I.normalized();
  pose.orientation.x = q_G_I.x();
  pose.orientation.y = q_G_I.y();
  pose.orientation.z = q_G_I.z();
  pose.orientation.w = q_G_I.w();
  return pose;
}

template <typename T>
std::string text(const T& value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

diagnostic_msgs::KeyValue kv(const std::string& key, const std::string& value) {
  diagnostic_msgs::KeyValue entry;
  entry.key = key;
  entry.value = value;
  return entry;
}

}  // namespace

nav_msgs::Odometry to_odometry(const EpochResult& result, const Frames& frames) {
  nav_msgs::Odometry odom;
  odom.header = header(result.t, frames.map);
  odom.child_frame_id = frames.body;
  odom.pose.pose = to_pose(result);
  // ROS order [x y z roll pitch yaw]; the filter's is [rot(3), pos(3)]: index i of ROS is (i + 3) % 6 of the filter.
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      odom.pose.covariance[static_cast<size_t>(i * 6 + j)] = result.pose_cov((i + 3) % 6, (j + 3) % 6);
  const Eigen::Vector3d v_I = result.q_G_I.normalized().conjugate() * result.v_G_I;
  odom.twist.twist.linear.x = v_I.x();
  odom.twist.twist.linear.y = v_I.y();
  odom.twist.twist.linear.z = v_I.z();
  return odom;
}

geometry_msgs::PoseStamped to_pose_stamped(const EpochResult& result, const Frames& frames) {
  geometry_msgs::PoseStamped pose;
  pose.header = header(result.t, frames.map);
  pose.pose = to_pose(result);
  return pose;
}

geometry_msgs::TransformStamped to_transform(const EpochResult& result, const Frames& frames) {
  geometry_msgs::TransformStamped tf;
  tf.header = header(result.t, frames.map);
  tf.child_frame_id = frames.body;
  const geometry_msgs::Pose pose = to_pose(result);
  tf.transform.translation.x = pose.position.x;
  tf.transform.translation.y = pose.position.y;
  tf.transform.translation.z = pose.position.z;
  tf.transform.rotation = pose.orientation;
  return tf;
}

sensor_msgs::PointCloud2 to_cloud(const std::vector<Eigen::Vector3f>& points, double t, const std::string& frame) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header = header(t, frame);
  cloud.height = 1;
  cloud.width = static_cast<uint32_t>(points.size());
  const char* names[3] = {"x", "y", "z"};
  for (uint32_t i = 0; i < 3; ++i) {
    sensor_msgs::PointField field;
    field.name = names[i];
    field.offset = 4 * i;
    field.datatype = sensor_msgs::PointField::FLOAT32;
    field.count = 1;
    cloud.fields.push_back(field);
  }
  cloud.is_bigendian = false;
  cloud.point_step = 12;
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_dense = true;
  cloud.data.resize(cloud.row_step);
  uint8_t* out = cloud.data.data();
  for (const Eigen::Vector3f& p : points) {
    std::memcpy(out, p.data(), 12);  // x86 and ARM hosts are little-endian, as declared
    out += 12;
  }
  return cloud;
}

diagnostic_msgs::DiagnosticArray to_status(const EpochResult& result, const NodeStats& stats) {
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time(result.t);
  diagnostic_msgs::DiagnosticStatus status;
  status.name = "liuw: odometry";
  status.hardware_id = "liuw";
  const bool warn = result.mode == Mode::kInit || result.degenerate;
  status.level = warn ? diagnostic_msgs::DiagnosticStatus::WARN : diagnostic_msgs::DiagnosticStatus::OK;
  status.message = std::string(to_string(result.mode)) + (result.degenerate ? ", LiDAR degenerate" : "");
  status.values = {
      kv("mode", to_string(result.mode)),
      kv("has_lidar", result.has_lidar ? "true" : "false"),
      kv("sigma_p_max", text(result.sigma_p_max)),
      kv("sigma_r_max", text(result.sigma_r_max)),
      kv("degenerate", result.degenerate ? "true" : "false"),
      kv("points_used", text(result.points_used)),
      kv("matched", text(result.matched)),
      kv("iterations", text(result.iterations)),
      kv("converged", result.converged ? "true" : "false"),
      kv("ms_total", text(result.ms_total)),
      kv("uwb_ranges_used", text(result.uwb_ranges_used)),
      kv("uwb_ranges_rejected", text(result.uwb_ranges_rejected)),
      kv("uwb_positions_used", text(result.uwb_positions_used)),
      kv("uwb_positions_rejected", text(result.uwb_positions_rejected)),
      kv("uwb_zone", text(result.uwb_zone)),
      kv("heading_known", result.heading_known ? "true" : "false"),
      kv("wheel_used", text(result.wheel_used)),
      kv("wheel_scale", text(result.wheel_scale)),
      kv("wheel_health", to_string(result.wheel_health)),
      kv("wheel_nhc_nis", text(result.wheel_nhc_nis)),
      kv("event", result.event),
      kv("queue_size", text(stats.queue_size)),
      kv("clouds_dropped", text(stats.clouds_dropped)),
      kv("lag_s", text(stats.lag)),
      kv("clock_jumps", text(stats.clock_jumps)),
  };
  array.status.push_back(status);
  return array;
}

visualization_msgs::Marker to_mode_marker(const EpochResult& result, const Frames& frames) {
  visualization_msgs::Marker marker;
  marker.header = header(result.t, frames.map);
  marker.ns = "liuw_mode";
  marker.id = 0;
  marker.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
  marker.action = visualization_msgs::Marker::ADD;
  marker.pose = to_pose(result);
  marker.pose.position.z += 2.0;
  marker.pose.orientation = geometry_msgs::Quaternion();
  marker.pose.orientation.w = 1.0;
  marker.scale.z = 0.8;  // text height [m]
  std::ostringstream label;
  label.precision(3);
  label << to_string(result.mode) << (result.degenerate ? " (degenerate)" : "") << "\nsigma_p " << result.sigma_p_max
        << "  sigma_r " << result.sigma_r_max;
  marker.text = label.str();
  marker.color.a = 1.0f;
  switch (result.mode) {  // LIU green, LIO cyan, LIW orange, init grey
    case Mode::kLIU: marker.color.g = 1.0f; break;
    case Mode::kLIO: marker.color.g = 0.8f; marker.color.b = 1.0f; break;
    case Mode::kLIW: marker.color.r = 1.0f; marker.color.g = 0.6f; break;
    case Mode::kInit: marker.color.r = marker.color.g = marker.color.b = 0.7f; break;
  }
  return marker;
}

}  // namespace liuw::ros_node
