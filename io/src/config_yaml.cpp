// YAML -> liuw::Config. Each section is read through a Section, which records the line of every key it
// reads and, at the end, rejects every key it was not asked for (typos must not silently keep a default).
#include "liuw/io/config_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "config_internal.hpp"

namespace liuw::io {
namespace detail {

void config_fail(const std::string& source, int line, const std::string& key, const std::string& why) {
  std::string where = source;
  if (line > 0) where += ":" + std::to_string(line);
  throw ConfigError(where + ": " + (key.empty() ? std::string() : key + ": ") + why);
}

}  // namespace detail

namespace {

using detail::config_fail;
using detail::KeyLines;

int line_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

struct ParseContext {
  std::string source;
  KeyLines lines;
};

/// One YAML mapping being read; `path` is its full key path ("" for the document root).
class Section {
 public:
  Section(const YAML::Node& node, std::string path, ParseContext& ctx)
      : path_(std::move(path)), ctx_(ctx), line_(line_of(node)) {
    if (!node || node.IsNull()) return;
    if (!node.IsMap()) fail(line_, path_, "expected a mapping of keys");
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail(line_of(kv.first), path_, "keys must be plain names");
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) fail(line_of(kv.first), full(key), "duplicate key");
      entries_.push_back({key, kv.second, line_of(kv.first), false});
    }
  }

  std::string full(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  int line() const { return line_; }
  const std::string& path() const { return path_; }

  /// The value node of `key` (an undefined node when absent); marks the key as known.
  YAML::Node child(const char* key) {
    known_.push_back(key);
    for (auto& e : entries_) {
      if (e.key == key) {
        e.used = true;
        ctx_.lines[full(key)] = e.line;
        return e.value;
      }
    }
    return YAML::Node(YAML::NodeType::Undefined);
  }

  void number(const char* key, double& out) {
    const YAML::Node n = child(key);
    if (n) out = as_number(n, full(key));
  }
  void integer(const char* key, int& out) {
    const YAML::Node n = child(key);
    if (n) out = as_scalar<int>(n, full(key), "an integer");
  }
  void flag(const char* key, bool& out) {
    const YAML::Node n = child(key);
    if (n) out = as_scalar<bool>(n, full(key), "true or false");
  }
  void text(const char* key, std::string& out) {
    const YAML::Node n = child(key);
    if (n) out = as_scalar<std::string>(n, full(key), "a string");
  }
  bool has(const char* key) const {
    for (const auto& e : entries_) {
      if (e.key == key) return true;
    }
    return false;
  }

  /// The sub-mapping under `key` (empty when absent).
  Section sub(const char* key) { return Section(child(key), full(key), ctx_); }

  /// Returns true when the key was present.
  bool vec3(const char* key, Eigen::Vector3d& out) {
    const YAML::Node n = child(key);
    if (!n) return false;
    const std::vector<double> v = numbers(n, full(key), 3);
    out = Eigen::Vector3d(v[0], v[1], v[2]);
    return true;
  }

  /// Rejects every key that was not asked for.
  void finish() const {
    for (const auto& e : entries_) {
      if (e.used) continue;
      std::string known;
      for (const auto& k : known_) known += (known.empty() ? "" : ", ") + k;
      fail(e.line, full(e.key), "unknown key (known keys here: " + known + ")");
    }
  }

  [[noreturn]] void fail(int line, const std::string& key, const std::string& why) const {
    config_fail(ctx_.source, line, key, why);
  }

  double as_number(const YAML::Node& n, const std::string& key) const {
    const double v = as_scalar<double>(n, key, "a number");
    if (!std::isfinite(v)) fail(line_of(n), key, "must be a finite number, got '" + n.Scalar() + "'");
    return v;
  }

  std::vector<double> numbers(const YAML::Node& n, const std::string& key, size_t count) const {
    if (!n.IsSequence() || n.size() != count) {
      fail(line_of(n), key, "expected a list of " + std::to_string(count) + " numbers");
    }
    std::vector<double> v;
    for (size_t i = 0; i < count; ++i) v.push_back(as_number(n[i], key + "[" + std::to_string(i) + "]"));
    return v;
  }

 private:
  template <class T>
  T as_scalar(const YAML::Node& n, const std::string& key, const char* what) const {
    if (!n.IsScalar()) fail(line_of(n), key, std::string("expected ") + what);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      fail(line_of(n), key, std::string("expected ") + what + ", got '" + n.Scalar() + "'");
    }
  }

  struct Entry {
    std::string key;
    YAML::Node value;
    int line;
    bool used;
  };
  std::string path_;
  ParseContext& ctx_;
  int line_;
  std::vector<Entry> entries_;
  std::vector<std::string> known_;
};

void read_topics(Section s, TopicsConfig& c) {
  s.text("imu", c.imu);
  s.text("lidar", c.lidar);
  s.text("wheel", c.wheel);
  s.text("uwb_range", c.uwb_range);
  s.text("uwb_position", c.uwb_position);
  s.finish();
}

void read_imu(Section s, ImuConfig& c) {
  s.number("gyro_noise", c.gyro_noise);
  s.number("accel_noise", c.accel_noise);
  s.number("gyro_bias_rw", c.gyro_bias_rw);
  s.number("accel_bias_rw", c.accel_bias_rw);
  s.number("gravity", c.gravity);
  s.number("max_gap", c.max_gap);
  s.finish();
}

void read_init(Section s, InitConfig& c) {
  s.number("stationary_time", c.stationary_time);
  s.number("max_accel_std", c.max_accel_std);
  if (s.vec3("p_G_I", c.p_G_I)) c.has_pose = true;
  s.number("yaw_deg", c.yaw_deg);
  s.number("pos_std", c.pos_std);
  s.number("rot_std", c.rot_std);
  s.number("yaw_std", c.yaw_std);
  s.number("vel_std", c.vel_std);
  s.number("gyro_bias_std", c.gyro_bias_std);
  s.number("accel_bias_std", c.accel_bias_std);
  s.number("gravity_std", c.gravity_std);
  s.finish();
}

void read_lidar(Section s, LidarConfig& c) {
  s.text("time_policy", c.time_policy);
  s.number("scan_period", c.scan_period);
  s.number("blind", c.blind);
  s.number("max_range", c.max_range);
  s.integer("point_stride", c.point_stride);
  s.number("voxel_size", c.voxel_size);
  s.number("noise_std", c.noise_std);
  s.integer("num_neighbors", c.num_neighbors);
  s.number("max_neighbor_dist", c.max_neighbor_dist);
  s.number("plane_threshold", c.plane_threshold);
  s.number("max_residual", c.max_residual);
  s.flag("deskew", c.deskew);
  s.integer("min_matches", c.min_matches);
  s.number("inlier_gate", c.inlier_gate);
  s.text("kernel", c.kernel);
  s.number("kernel_scale", c.kernel_scale);
  s.finish();
}

void read_map(Section s, MapConfig& c) {
  s.number("voxel_size", c.voxel_size);
  s.integer("max_points_per_voxel", c.max_points_per_voxel);
  s.number("min_point_distance", c.min_point_distance);
  s.number("local_radius", c.local_radius);
  s.number("output_resolution", c.output_resolution);
  s.finish();
}

void read_iekf(Section s, IekfConfig& c) {
  s.integer("max_iterations", c.max_iterations);
  s.number("convergence_eps", c.convergence_eps);
  s.finish();
}

std::vector<Anchor> read_anchors(const YAML::Node& n, const std::string& key, ParseContext& ctx) {
  if (!n.IsSequence()) config_fail(ctx.source, line_of(n), key, "expected a list of {id, position}");
  std::vector<Anchor> anchors;
  for (size_t i = 0; i < n.size(); ++i) {
    Section a(n[i], key + "[" + std::to_string(i) + "]", ctx);
    ctx.lines[a.path()] = line_of(n[i]);
    if (!n[i].IsMap()) a.fail(line_of(n[i]), a.path(), "expected a mapping {id, position}");
    Anchor anchor;
    if (!a.has("id")) a.fail(a.line(), a.full("id"), "missing (every anchor needs an integer id)");
    a.integer("id", anchor.id);
    if (!a.vec3("position", anchor.p_G)) {
      a.fail(a.line(), a.full("position"), "missing (every anchor needs position: [x, y, z] in G)");
    }
    a.finish();
    anchors.push_back(anchor);
  }
  return anchors;
}

void read_uwb(Section s, UwbConfig& c, ParseContext& ctx) {
  s.flag("enabled", c.enabled);
  s.text("measurement", c.measurement);
  if (const YAML::Node a = s.child("anchors")) c.anchors = read_anchors(a, s.full("anchors"), ctx);
  s.number("range_std", c.range_std);
  s.number("range_bias", c.range_bias);
  s.number("position_std", c.position_std);
  s.number("gate_chi2_range", c.gate_chi2_range);
  s.number("gate_chi2_position", c.gate_chi2_position);
  s.vec3("sphere_center", c.sphere_center);
  s.number("sphere_radius", c.sphere_radius);
  s.number("max_age", c.max_age);
  s.finish();
}

void read_wheel(Section s, WheelConfig& c) {
  s.flag("enabled", c.enabled);
  s.vec3("noise_std", c.noise_std);
  s.text("fuse_in", c.fuse_in);
  s.flag("estimate_scale", c.estimate_scale);
  s.number("scale_std", c.scale_std);
  s.number("scale_rw", c.scale_rw);
  s.number("min_speed_for_scale", c.min_speed_for_scale);
  s.number("max_age", c.max_age);
  s.finish();
}

void read_degeneracy(Section s, DegeneracyConfig& c) {
  s.text("matrix", c.matrix);
  s.text("normalization", c.normalization);
  s.text("combine", c.combine);
  s.number("threshold_p", c.threshold_p);
  s.number("threshold_r", c.threshold_r);
  s.flag("project_lidar", c.project_lidar);
  s.finish();
}

void read_modes(Section s, ModeConfig& c) {
  s.number("sphere_margin", c.sphere_margin);
  s.number("exit_ratio", c.exit_ratio);
  s.integer("min_scans", c.min_scans);
  s.finish();
}

void read_pipeline(Section s, PipelineConfig& c) {
  s.number("max_lidar_gap", c.max_lidar_gap);
  s.number("buffer_window", c.buffer_window);
  s.integer("threads", c.threads);
  s.finish();
}

/// Roll, pitch, yaw in degrees -> R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Quaterniond quaternion_from_rpy_deg(const Eigen::Vector3d& rpy_deg) {
  const Eigen::Vector3d r = rpy_deg * (M_PI / 180.0);
  return Eigen::Quaterniond(Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()));
}

void read_extrinsic(Section s, ExtrinsicConfig& c) {
  s.vec3("translation", c.p_I_X);
  Eigen::Vector3d rpy_deg;
  const bool has_rpy = s.vec3("rpy_deg", rpy_deg);
  const YAML::Node q = s.child("quaternion_xyzw");
  if (has_rpy && q) s.fail(line_of(q), s.full("quaternion_xyzw"), "give either rpy_deg or quaternion_xyzw, not both");
  if (has_rpy) c.q_I_X = quaternion_from_rpy_deg(rpy_deg);
  if (q) {
    const std::vector<double> v = s.numbers(q, s.full("quaternion_xyzw"), 4);
    Eigen::Quaterniond quat(v[3], v[0], v[1], v[2]);
    const double norm = quat.norm();
    if (std::abs(norm - 1.0) > 1e-2) {
      s.fail(line_of(q), s.full("quaternion_xyzw"), "not a unit quaternion (norm " + std::to_string(norm) + ")");
    }
    if (std::abs(norm - 1.0) > 1e-12) quat.normalize();  // keeps exact round trips of unit input
    c.q_I_X = quat;
  }
  s.flag("estimate", c.estimate);
  s.number("rot_std", c.rot_std);
  s.number("pos_std", c.pos_std);
  s.finish();
}

void read_extrinsics(Section s, Config& c) {
  read_extrinsic(s.sub("T_I_L"), c.T_I_L);
  read_extrinsic(s.sub("T_I_U"), c.T_I_U);
  read_extrinsic(s.sub("T_I_W"), c.T_I_W);
  s.finish();
}

Config parse_root(const YAML::Node& root, ParseContext& ctx) {
  Config c;
  Section s(root, "", ctx);
  read_topics(s.sub("topics"), c.topics);
  read_imu(s.sub("imu"), c.imu);
  read_init(s.sub("init"), c.init);
  read_lidar(s.sub("lidar"), c.lidar);
  read_map(s.sub("map"), c.map);
  read_iekf(s.sub("iekf"), c.iekf);
  read_uwb(s.sub("uwb"), c.uwb, ctx);
  read_wheel(s.sub("wheel"), c.wheel);
  read_degeneracy(s.sub("degeneracy"), c.degeneracy);
  read_modes(s.sub("modes"), c.modes);
  read_pipeline(s.sub("pipeline"), c.pipeline);
  read_extrinsics(s.sub("extrinsics"), c);
  s.finish();
  return c;
}

}  // namespace

Config parse_config(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    config_fail(source, e.mark.is_null() ? 0 : e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    config_fail(source, 0, "", std::string("YAML error: ") + e.what());
  }
  ParseContext ctx{source, {}};
  Config c;
  try {
    c = parse_root(root, ctx);
  } catch (const YAML::Exception& e) {  // defensive: any yaml-cpp error becomes a ConfigError
    config_fail(source, e.mark.is_null() ? 0 : e.mark.line + 1, "", std::string("YAML error: ") + e.msg);
  }
  detail::validate_config(c, source, &ctx.lines);
  return c;
}

Config load_config(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open the config file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(path + ": cannot read the config file");
  return parse_config(text.str(), path);
}

void save_config(const Config& config, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw ConfigError(path + ": cannot open for writing");
  out << to_yaml(config);
  out.flush();
  if (!out) throw ConfigError(path + ": write failed");
}

void validate_config(const Config& config, const std::string& source) {
  detail::validate_config(config, source, nullptr);
}

}  // namespace liuw::io
