// Range and consistency checks of a Config. Each failure names the full key (and its line when the config
// came from parse_config).
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <set>
#include <string>

#include "config_internal.hpp"
#include "liuw/io/config_yaml.hpp"

namespace liuw::io::detail {
namespace {

class Checker {
 public:
  Checker(const std::string& source, const KeyLines* lines) : source_(source), lines_(lines) {}

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    config_fail(source_, line(key), key, why);
  }

  void positive(const std::string& key, double v) const {
    if (!std::isfinite(v) || v <= 0.0) fail(key, "must be > 0, got " + fmt(v));
  }
  void non_negative(const std::string& key, double v) const {
    if (!std::isfinite(v) || v < 0.0) fail(key, "must be >= 0, got " + fmt(v));
  }
  void finite(const std::string& key, double v) const {
    if (!std::isfinite(v)) fail(key, "must be a finite number");
  }
  void finite(const std::string& key, const Eigen::Vector3d& v) const {
    if (!v.allFinite()) fail(key, "must be 3 finite numbers");
  }
  void at_least(const std::string& key, int v, int lo) const {
    if (v < lo) fail(key, "must be >= " + std::to_string(lo) + ", got " + std::to_string(v));
  }
  void one_of(const std::string& key, const std::string& v, std::initializer_list<const char*> allowed) const {
    std::string list;
    for (const char* a : allowed) {
      if (v == a) return;
      list += (list.empty() ? "" : ", ") + std::string("\"") + a + "\"";
    }
    fail(key, "\"" + v + "\" is not one of " + list);
  }

 private:
  static std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }
  /// Line of the key, else of the nearest enclosing key that was given, else 0 (unknown).
  int line(std::string key) const {
    if (!lines_) return 0;
    while (!key.empty()) {
      const auto it = lines_->find(key);
      if (it != lines_->end()) return it->second;
      const size_t cut = key.find_last_of(".[");
      if (cut == std::string::npos) break;
      key.resize(cut);
    }
    return 0;
  }
  const std::string& source_;
  const KeyLines* lines_;
};

void check_topics(const Checker& k, const TopicsConfig& t) {
  if (t.imu.empty()) k.fail("topics.imu", "must not be empty: the IMU drives the filter");
  if (t.lidar.empty()) k.fail("topics.lidar", "must not be empty: the LiDAR is required");
}

void check_imu(const Checker& k, const ImuConfig& c) {
  k.positive("imu.gyro_noise", c.gyro_noise);
  k.positive("imu.accel_noise", c.accel_noise);
  k.positive("imu.gyro_bias_rw", c.gyro_bias_rw);
  k.positive("imu.accel_bias_rw", c.accel_bias_rw);
  k.positive("imu.gravity", c.gravity);
  k.positive("imu.max_gap", c.max_gap);
}

void check_init(const Checker& k, const InitConfig& c) {
  k.positive("init.stationary_time", c.stationary_time);
  k.positive("init.max_accel_std", c.max_accel_std);
  k.finite("init.p_G_I", c.p_G_I);
  k.finite("init.yaw_deg", c.yaw_deg);
  k.non_negative("init.pos_std", c.pos_std);
  k.non_negative("init.rot_std", c.rot_std);
  k.non_negative("init.yaw_std", c.yaw_std);
  k.non_negative("init.vel_std", c.vel_std);
  k.non_negative("init.gyro_bias_std", c.gyro_bias_std);
  k.non_negative("init.accel_bias_std", c.accel_bias_std);
  k.non_negative("init.gravity_std", c.gravity_std);
}

void check_lidar(const Checker& k, const LidarConfig& c) {
  k.one_of("lidar.time_policy", c.time_policy, {"require", "uniform"});
  k.positive("lidar.scan_period", c.scan_period);
  k.non_negative("lidar.blind", c.blind);
  k.positive("lidar.max_range", c.max_range);
  if (c.max_range <= c.blind) k.fail("lidar.max_range", "must be greater than lidar.blind");
  k.at_least("lidar.point_stride", c.point_stride, 1);
  k.non_negative("lidar.voxel_size", c.voxel_size);
  k.positive("lidar.noise_std", c.noise_std);
  k.at_least("lidar.num_neighbors", c.num_neighbors, 3);
  k.positive("lidar.max_neighbor_dist", c.max_neighbor_dist);
  k.positive("lidar.plane_threshold", c.plane_threshold);
  k.positive("lidar.max_residual", c.max_residual);
  k.non_negative("lidar.inlier_gate", c.inlier_gate);
  k.one_of("lidar.kernel", c.kernel, {"cauchy", "gm"});
  k.positive("lidar.kernel_scale", c.kernel_scale);
  k.at_least("lidar.min_matches", c.min_matches, 0);
}

void check_map(const Checker& k, const MapConfig& c) {
  k.positive("map.voxel_size", c.voxel_size);
  k.at_least("map.max_points_per_voxel", c.max_points_per_voxel, 1);
  k.non_negative("map.min_point_distance", c.min_point_distance);
  k.positive("map.local_radius", c.local_radius);
  k.non_negative("map.output_resolution", c.output_resolution);
}

void check_iekf(const Checker& k, const IekfConfig& c) {
  k.at_least("iekf.max_iterations", c.max_iterations, 1);
  k.positive("iekf.convergence_eps", c.convergence_eps);
}

void check_uwb(const Checker& k, const UwbConfig& c) {
  k.one_of("uwb.measurement", c.measurement, {"ranges", "position", "both"});
  std::set<int> ids;
  for (size_t i = 0; i < c.anchors.size(); ++i) {
    const std::string key = "uwb.anchors[" + std::to_string(i) + "]";
    if (!ids.insert(c.anchors[i].id).second) {
      k.fail(key + ".id", "duplicate anchor id " + std::to_string(c.anchors[i].id));
    }
    k.finite(key + ".position", c.anchors[i].p_G);
  }
  if (c.enabled && c.measurement != "position" && c.anchors.empty()) {
    k.fail("uwb.anchors",
           "uwb.enabled with measurement \"" + c.measurement + "\" needs anchors (or set uwb.enabled: false)");
  }
  k.positive("uwb.range_std", c.range_std);
  k.finite("uwb.range_bias", c.range_bias);
  k.positive("uwb.position_std", c.position_std);
  k.positive("uwb.gate_chi2_range", c.gate_chi2_range);
  k.positive("uwb.gate_chi2_position", c.gate_chi2_position);
  k.finite("uwb.sphere_center", c.sphere_center);
  k.positive("uwb.sphere_radius", c.sphere_radius);
  k.positive("uwb.max_age", c.max_age);
}

void check_wheel(const Checker& k, const WheelConfig& c) {
  for (int i = 0; i < 3; ++i) k.positive("wheel.noise_std[" + std::to_string(i) + "]", c.noise_std[i]);
  k.one_of("wheel.fuse_in", c.fuse_in, {"liw", "always"});
  k.non_negative("wheel.scale_std", c.scale_std);
  k.non_negative("wheel.scale_rw", c.scale_rw);
  k.non_negative("wheel.min_speed_for_scale", c.min_speed_for_scale);
  k.positive("wheel.max_age", c.max_age);
}

void check_degeneracy(const Checker& k, const DegeneracyConfig& c) {
  k.one_of("degeneracy.matrix", c.matrix, {"BtB", "B"});
  k.one_of("degeneracy.normalization", c.normalization, {"sqrt", "none", "trace"});
  k.one_of("degeneracy.combine", c.combine, {"or", "and", "translation"});
  k.positive("degeneracy.threshold_p", c.threshold_p);
  k.positive("degeneracy.threshold_r", c.threshold_r);
}

void check_modes(const Checker& k, const ModeConfig& c, const UwbConfig& uwb) {
  k.non_negative("modes.sphere_margin", c.sphere_margin);
  if (c.sphere_margin >= uwb.sphere_radius) k.fail("modes.sphere_margin", "must be smaller than uwb.sphere_radius");
  if (!std::isfinite(c.exit_ratio) || c.exit_ratio <= 0.0 || c.exit_ratio > 1.0) {
    k.fail("modes.exit_ratio", "must be in (0, 1]");
  }
  k.at_least("modes.min_scans", c.min_scans, 1);
}

void check_pipeline(const Checker& k, const PipelineConfig& c) {
  k.positive("pipeline.max_lidar_gap", c.max_lidar_gap);
  k.positive("pipeline.buffer_window", c.buffer_window);
  k.at_least("pipeline.threads", c.threads, 0);
}

void check_extrinsic(const Checker& k, const std::string& key, const ExtrinsicConfig& e) {
  k.finite(key + ".translation", e.p_I_X);
  if (!e.q_I_X.coeffs().allFinite() || std::abs(e.q_I_X.norm() - 1.0) > 1e-6) {
    k.fail(key + ".quaternion_xyzw", "must be a unit quaternion");
  }
  k.non_negative(key + ".rot_std", e.rot_std);
  k.non_negative(key + ".pos_std", e.pos_std);
  if (e.estimate && (e.rot_std <= 0.0 || e.pos_std <= 0.0)) {
    k.fail(key + ".estimate", "an estimated extrinsic needs rot_std > 0 and pos_std > 0");
  }
}

}  // namespace

void validate_config(const Config& c, const std::string& source, const KeyLines* lines) {
  const Checker k(source, lines);
  check_topics(k, c.topics);
  check_imu(k, c.imu);
  check_init(k, c.init);
  check_lidar(k, c.lidar);
  check_map(k, c.map);
  check_iekf(k, c.iekf);
  check_uwb(k, c.uwb);
  check_wheel(k, c.wheel);
  check_degeneracy(k, c.degeneracy);
  check_modes(k, c.modes, c.uwb);
  check_pipeline(k, c.pipeline);
  check_extrinsic(k, "extrinsics.T_I_L", c.T_I_L);
  check_extrinsic(k, "extrinsics.T_I_U", c.T_I_U);
  check_extrinsic(k, "extrinsics.T_I_W", c.T_I_W);
}

}  // namespace liuw::io::detail
