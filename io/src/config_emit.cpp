// liuw::Config -> YAML text. Every field is written, numbers with the fewest digits that read back to the
// same double, so that parse_config(to_yaml(c)) == c exactly.
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "liuw/io/config_yaml.hpp"

namespace liuw::io {
namespace {

std::string num(double v) {
  char buf[64];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  // A bare integer such as "1" would read back fine, but "1.0" documents that the key is a real number.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string str(const std::string& v) {
  std::string out = "\"";
  for (const char ch : v) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

std::string vec(const Eigen::Vector3d& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

const char* flag(bool b) { return b ? "true" : "false"; }

/// Writes "  key: value\n" lines under a section header.
class Writer {
 public:
  void section(const char* name) { out_ << name << ":\n"; }
  void key(const char* k, const std::string& value, int indent = 2) {
    out_ << std::string(static_cast<size_t>(indent), ' ') << k << ": " << value << "\n";
  }
  void key(const char* k, double value, int indent = 2) { key(k, num(value), indent); }
  void key(const char* k, int value, int indent = 2) { key(k, std::to_string(value), indent); }
  void key(const char* k, bool value, int indent = 2) { key(k, std::string(flag(value)), indent); }
  void raw(const std::string& line) { out_ << line << "\n"; }
  std::string text() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

void write_extrinsic(Writer& w, const char* name, const ExtrinsicConfig& e) {
  w.raw(std::string("  ") + name + ":");
  w.key("translation", vec(e.p_I_X), 4);
  const Eigen::Quaterniond& q = e.q_I_X;
  w.key("quaternion_xyzw", "[" + num(q.x()) + ", " + num(q.y()) + ", " + num(q.z()) + ", " + num(q.w()) + "]", 4);
  w.key("estimate", e.estimate, 4);
  w.key("rot_std", e.rot_std, 4);
  w.key("pos_std", e.pos_std, 4);
}

}  // namespace

std::string to_yaml(const Config& c) {
  Writer w;
  w.raw("# liuw configuration; docs/config.md documents every key.");
  w.section("topics");
  w.key("imu", str(c.topics.imu));
  w.key("lidar", str(c.topics.lidar));
  w.key("wheel", str(c.topics.wheel));
  w.key("uwb_range", str(c.topics.uwb_range));
  w.key("uwb_position", str(c.topics.uwb_position));
  w.section("imu");
  w.key("gyro_noise", c.imu.gyro_noise);
  w.key("accel_noise", c.imu.accel_noise);
  w.key("gyro_bias_rw", c.imu.gyro_bias_rw);
  w.key("accel_bias_rw", c.imu.accel_bias_rw);
  w.key("gravity", c.imu.gravity);
  w.key("max_gap", c.imu.max_gap);
  w.section("init");
  w.key("stationary_time", c.init.stationary_time);
  w.key("max_accel_std", c.init.max_accel_std);
  if (c.init.has_pose) w.key("p_G_I", vec(c.init.p_G_I));
  w.key("yaw_deg", c.init.yaw_deg);
  w.key("pos_std", c.init.pos_std);
  w.key("rot_std", c.init.rot_std);
  w.key("yaw_std", c.init.yaw_std);
  w.key("vel_std", c.init.vel_std);
  w.key("gyro_bias_std", c.init.gyro_bias_std);
  w.key("accel_bias_std", c.init.accel_bias_std);
  w.key("gravity_std", c.init.gravity_std);
  w.section("lidar");
  w.key("time_policy", str(c.lidar.time_policy));
  w.key("scan_period", c.lidar.scan_period);
  w.key("blind", c.lidar.blind);
  w.key("max_range", c.lidar.max_range);
  w.key("point_stride", c.lidar.point_stride);
  w.key("voxel_size", c.lidar.voxel_size);
  w.key("noise_std", c.lidar.noise_std);
  w.key("num_neighbors", c.lidar.num_neighbors);
  w.key("max_neighbor_dist", c.lidar.max_neighbor_dist);
  w.key("plane_threshold", c.lidar.plane_threshold);
  w.key("max_residual", c.lidar.max_residual);
  w.key("deskew", c.lidar.deskew);
  w.key("min_matches", c.lidar.min_matches);
  w.key("inlier_gate", c.lidar.inlier_gate);
  w.key("kernel", c.lidar.kernel);
  w.key("kernel_scale", c.lidar.kernel_scale);
  w.section("map");
  w.key("voxel_size", c.map.voxel_size);
  w.key("max_points_per_voxel", c.map.max_points_per_voxel);
  w.key("min_point_distance", c.map.min_point_distance);
  w.key("local_radius", c.map.local_radius);
  w.key("output_resolution", c.map.output_resolution);
  w.section("iekf");
  w.key("max_iterations", c.iekf.max_iterations);
  w.key("convergence_eps", c.iekf.convergence_eps);
  w.section("uwb");
  w.key("enabled", c.uwb.enabled);
  w.key("measurement", str(c.uwb.measurement));
  if (c.uwb.anchors.empty()) {
    w.key("anchors", std::string("[]"));
  } else {
    w.raw("  anchors:");
    for (const Anchor& a : c.uwb.anchors) {
      w.raw("    - id: " + std::to_string(a.id));
      w.raw("      position: " + vec(a.p_G));
    }
  }
  w.key("range_std", c.uwb.range_std);
  w.key("range_bias", c.uwb.range_bias);
  w.key("position_std", c.uwb.position_std);
  w.key("gate_chi2_range", c.uwb.gate_chi2_range);
  w.key("gate_chi2_position", c.uwb.gate_chi2_position);
  w.key("sphere_center", vec(c.uwb.sphere_center));
  w.key("sphere_radius", c.uwb.sphere_radius);
  w.key("max_age", c.uwb.max_age);
  w.section("wheel");
  w.key("enabled", c.wheel.enabled);
  w.key("noise_std", vec(c.wheel.noise_std));
  w.key("fuse_in", str(c.wheel.fuse_in));
  w.key("estimate_scale", c.wheel.estimate_scale);
  w.key("scale_std", c.wheel.scale_std);
  w.key("scale_rw", c.wheel.scale_rw);
  w.key("min_speed_for_scale", c.wheel.min_speed_for_scale);
  w.key("max_age", c.wheel.max_age);
  w.section("degeneracy");
  w.key("matrix", str(c.degeneracy.matrix));
  w.key("normalization", str(c.degeneracy.normalization));
  w.key("combine", str(c.degeneracy.combine));
  w.key("threshold_p", c.degeneracy.threshold_p);
  w.key("threshold_r", c.degeneracy.threshold_r);
  w.key("project_lidar", c.degeneracy.project_lidar);
  w.section("modes");
  w.key("sphere_margin", c.modes.sphere_margin);
  w.key("exit_ratio", c.modes.exit_ratio);
  w.key("min_scans", c.modes.min_scans);
  w.section("pipeline");
  w.key("max_lidar_gap", c.pipeline.max_lidar_gap);
  w.key("buffer_window", c.pipeline.buffer_window);
  w.key("threads", c.pipeline.threads);
  w.section("extrinsics");
  write_extrinsic(w, "T_I_L", c.T_I_L);
  write_extrinsic(w, "T_I_U", c.T_I_U);
  write_extrinsic(w, "T_I_W", c.T_I_W);
  return w.text();
}

}  // namespace liuw::io
