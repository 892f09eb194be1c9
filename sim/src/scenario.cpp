#include "liuw/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace liuw::sim {

namespace fs = std::filesystem;

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Quaterniond from_rpy_deg(const Eigen::Vector3d& rpy) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(rpy.z() * kDeg, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(rpy.y() * kDeg, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(rpy.x() * kDeg, Eigen::Vector3d::UnitX()));
}

// Reads one YAML map, checking that every key is known; errors name the file, the key path and the line.
class Reader {
 public:
  Reader(const YAML::Node& node, std::string source, std::string path)
      : node_(node), source_(std::move(source)), path_(std::move(path)) {
    if (!node_.IsMap()) fail("", "must be a map");
  }
  ~Reader() = default;
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  [[noreturn]] void fail(const std::string& key, const std::string& what, const YAML::Node* at = nullptr) const {
    const YAML::Mark m = at ? at->Mark() : node_.Mark();
    std::ostringstream os;
    os << source_ << ":" << (m.line >= 0 ? m.line + 1 : 0) << ": key '" << key_path(key) << "' " << what;
    throw ScenarioError(os.str());
  }
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  template <typename T>
  void get(const std::string& key, T& value) {
    seen_.insert(key);
    const YAML::Node n = node_[key];
    if (!n) return;
    try {
      value = n.as<T>();
    } catch (const YAML::Exception&) {
      fail(key, "has the wrong type", &n);
    }
  }
  void get_positive(const std::string& key, double& value) {
    get(key, value);
    if (!(value > 0.0)) fail(key, "must be > 0", nullptr);
  }
  void get_nonneg(const std::string& key, double& value) {
    get(key, value);
    if (!(value >= 0.0)) fail(key, "must be >= 0", nullptr);
  }
  void get_vec3(const std::string& key, Eigen::Vector3d& v) {
    seen_.insert(key);
    const YAML::Node n = node_[key];
    if (!n) return;
    if (!n.IsSequence() || n.size() != 3) fail(key, "must be a list of 3 numbers", &n);
    try {
      for (int i = 0; i < 3; ++i) v[i] = n[i].as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "must be a list of 3 numbers", &n);
    }
  }
  /// A child map (nullopt-like: returns an undefined node if absent).
  YAML::Node child(const std::string& key, bool sequence = false) {
    seen_.insert(key);
    const YAML::Node n = node_[key];
    if (n && sequence && !n.IsSequence()) fail(key, "must be a list", &n);
    if (n && !sequence && !n.IsMap()) fail(key, "must be a map", &n);
    return n;
  }
  void finish() const {
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!seen_.count(k)) fail(k, "is unknown", &kv.first);
    }
  }
  const std::string& source() const { return source_; }

 private:
  YAML::Node node_;
  std::string source_, path_;
  std::set<std::string> seen_;
};

void read_extrinsic(Reader& parent, const std::string& key, Extrinsic& e) {
  const YAML::Node n = parent.child(key);
  if (!n) return;
  Reader r(n, parent.source(), parent.key_path(key));
  r.get_vec3("translation", e.p_I_X);
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  r.get_vec3("rpy_deg", rpy);
  e.q_I_X = from_rpy_deg(rpy);
  r.finish();
}

TimeWindow read_window(Reader& r) {
  TimeWindow w;
  r.get_nonneg("t_begin", w.t_begin);
  r.get_nonneg("t_end", w.t_end);
  if (!(w.t_end > w.t_begin)) r.fail("t_end", "must be > t_begin");
  return w;
}

void read_tunnel(Reader& top, TunnelSpec& t) {
  const YAML::Node n = top.child("tunnel");
  if (!n) return;
  Reader r(n, top.source(), "tunnel");
  r.get_positive("width", t.width);
  r.get_positive("height", t.height);
  r.get_vec3("start", t.start);
  r.get("heading_deg", t.heading_deg);
  r.get("back_wall", t.back_wall);
  r.get("end_wall", t.end_wall);
  if (const YAML::Node segs = r.child("segments", true)) {
    t.segments.clear();
    for (size_t i = 0; i < segs.size(); ++i) {
      Reader s(segs[i], top.source(), "tunnel.segments[" + std::to_string(i) + "]");
      SegmentSpec spec;
      s.get("type", spec.type);
      if (spec.type != "straight" && spec.type != "arc") s.fail("type", "must be straight or arc");
      if (spec.type == "straight") s.get_positive("length", spec.length);
      if (spec.type == "arc") s.get_positive("radius", spec.radius);
      s.get("angle_deg", spec.angle_deg);
      s.get("grade", spec.grade);
      s.get("pipe", spec.pipe);
      s.get("length", spec.length);
      s.get("radius", spec.radius);
      s.finish();
      t.segments.push_back(spec);
    }
  }
  if (const YAML::Node zones = r.child("structure", true)) {
    t.structure.clear();
    for (size_t i = 0; i < zones.size(); ++i) {
      Reader s(zones[i], top.source(), "tunnel.structure[" + std::to_string(i) + "]");
      StructureZone z;
      s.get("segment", z.segment);
      s.get_nonneg("s_begin", z.s_begin);
      s.get_nonneg("s_end", z.s_end);
      s.get_nonneg("arch_spacing", z.arch_spacing);
      s.get_nonneg("cabinet_spacing", z.cabinet_spacing);
      s.get_nonneg("prop_spacing", z.prop_spacing);
      s.get_nonneg("niche_spacing", z.niche_spacing);
      s.get("crosscuts", z.crosscuts);
      s.finish();
      t.structure.push_back(z);
    }
  }
  r.finish();
}

void read_motion(Reader& top, MotionSpec& m) {
  const YAML::Node n = top.child("motion");
  if (!n) return;
  Reader r(n, top.source(), "motion");
  r.get_vec3("p_G_I", m.p_G_I);
  r.get_positive("speed", m.speed);
  r.get_nonneg("still_start", m.still_start);
  r.get_nonneg("still_end", m.still_end);
  r.get_positive("accel_time", m.accel_time);
  r.get_nonneg("travel", m.travel);
  r.get_positive("turn_transition", m.turn_transition);
  r.get_nonneg("roll_amp_deg", m.roll_amp_deg);
  r.get_nonneg("pitch_amp_deg", m.pitch_amp_deg);
  r.get_positive("bump_wavelength", m.bump_wavelength);
  r.finish();
}

void read_lidar(Reader& top, LidarSpec& l) {
  const YAML::Node n = top.child("lidar");
  if (!n) return;
  Reader r(n, top.source(), "lidar");
  r.get("layout", l.layout);
  if (l.layout != "robosense" && l.layout != "velodyne") r.fail("layout", "must be robosense or velodyne");
  r.get_positive("rate", l.rate);
  r.get_positive("azimuth_step_deg", l.azimuth_step_deg);
  r.get_nonneg("range_noise", l.range_noise);
  r.get_nonneg("dropout", l.dropout);
  r.get_nonneg("min_range", l.min_range);
  r.get_positive("dust_cap", l.dust_cap);
  r.get_nonneg("extinction", l.extinction);
  r.get_positive("ref_reflectivity", l.ref_reflectivity);
  r.get_positive("ref_range", l.ref_range);
  read_extrinsic(r, "extrinsic", l.extrinsic);
  r.finish();
}

void read_imu(Reader& top, ImuSpec& m) {
  const YAML::Node n = top.child("imu");
  if (!n) return;
  Reader r(n, top.source(), "imu");
  r.get_positive("rate", m.rate);
  r.get_nonneg("gyro_noise", m.gyro_noise);
  r.get_nonneg("accel_noise", m.accel_noise);
  r.get_nonneg("gyro_bias_rw", m.gyro_bias_rw);
  r.get_nonneg("accel_bias_rw", m.accel_bias_rw);
  r.get_vec3("gyro_bias", m.gyro_bias);
  r.get_vec3("accel_bias", m.accel_bias);
  r.get_positive("gravity", m.gravity);
  r.finish();
}

void read_wheel(Reader& top, WheelSpec& w) {
  const YAML::Node n = top.child("wheel");
  if (!n) return;
  Reader r(n, top.source(), "wheel");
  r.get_positive("rate", w.rate);
  r.get("scale_error", w.scale_error);
  r.get_nonneg("speed_noise", w.speed_noise);
  r.get_nonneg("yaw_rate_noise", w.yaw_rate_noise);
  if (const YAML::Node zones = r.child("slip_zones", true)) {
    w.slip_zones.clear();
    for (size_t i = 0; i < zones.size(); ++i) {
      Reader s(zones[i], top.source(), "wheel.slip_zones[" + std::to_string(i) + "]");
      SlipZone z;
      s.get_nonneg("d_begin", z.d_begin);
      s.get_nonneg("d_end", z.d_end);
      s.get("slip", z.slip);
      s.finish();
      w.slip_zones.push_back(z);
    }
  }
  read_extrinsic(r, "extrinsic", w.extrinsic);
  r.finish();
}

void read_uwb(Reader& top, UwbSpec& u) {
  const YAML::Node n = top.child("uwb");
  if (!n) return;
  Reader r(n, top.source(), "uwb");
  r.get("enabled", u.enabled);
  if (const YAML::Node anchors = r.child("anchors", true)) {
    u.anchors.clear();
    for (size_t i = 0; i < anchors.size(); ++i) {
      Reader s(anchors[i], top.source(), "uwb.anchors[" + std::to_string(i) + "]");
      Anchor a;
      s.get("id", a.id);
      a.p_G = Eigen::Vector3d::Constant(std::nan(""));
      s.get_vec3("position", a.p_G);
      if (!a.p_G.allFinite()) s.fail("position", "is missing");
      s.finish();
      u.anchors.push_back(a);
    }
  }
  r.get("silent", u.silent);
  r.get_vec3("sphere_center", u.sphere_center);
  r.get_positive("sphere_radius", u.sphere_radius);
  r.get_positive("rate", u.rate);
  r.get_positive("position_rate", u.position_rate);
  r.get_nonneg("range_std", u.range_std);
  r.get("range_bias", u.range_bias);
  r.get_nonneg("nlos_prob", u.nlos_prob);
  r.get_nonneg("nlos_min", u.nlos_min);
  r.get_nonneg("nlos_max", u.nlos_max);
  read_extrinsic(r, "extrinsic", u.extrinsic);
  r.finish();
}

void read_faults(Reader& top, FaultSpec& f) {
  const YAML::Node n = top.child("faults");
  if (!n) return;
  Reader r(n, top.source(), "faults");
  auto windows = [&](const std::string& key, auto&& each) {
    if (const YAML::Node list = r.child(key, true)) {
      for (size_t i = 0; i < list.size(); ++i) {
        Reader w(list[i], top.source(), "faults." + key + "[" + std::to_string(i) + "]");
        each(w);
        w.finish();
      }
    }
  };
  windows("lidar_blackout", [&](Reader& w) { f.lidar_blackout.push_back(read_window(w)); });
  windows("imu_gap", [&](Reader& w) { f.imu_gap.push_back(read_window(w)); });
  windows("uwb_dropout", [&](Reader& w) {
    FaultSpec::AnchorDropout d;
    d.window = read_window(w);
    w.get("anchor", d.anchor);
    f.uwb_dropout.push_back(d);
  });
  windows("uwb_nlos_burst", [&](Reader& w) {
    FaultSpec::NlosBurst b;
    b.window = read_window(w);
    w.get_nonneg("prob", b.prob);
    f.uwb_nlos_burst.push_back(b);
  });
  windows("wheel_slip", [&](Reader& w) {
    FaultSpec::SlipWindow s;
    s.window = read_window(w);
    w.get("slip", s.slip);
    f.wheel_slip.push_back(s);
  });
  windows("wheel_stuck", [&](Reader& w) { f.wheel_stuck.push_back(read_window(w)); });
  r.finish();
}

}  // namespace

Scenario default_scenario() {
  Scenario s;
  s.description = "The paper's field layout: structured outer tunnel with UWB, a junction, a plain inner tunnel";
  // Centreline from the back wall at x = 6 m: outer straight to x = 52, a 90-degree junction turn, inner straight.
  s.tunnel.segments = {{"straight", 46.0, 10.0, 0.0, 0.0, false},
                       {"arc", 0.0, 5.0, 90.0, 0.0, false},
                       {"straight", 250.0, 10.0, 0.0, 0.0, true}};
  StructureZone outer;
  outer.segment = 0, outer.s_begin = 0.0, outer.s_end = 39.0;  // structure up to x = 45 m
  outer.crosscuts = {26.0};
  s.tunnel.structure = {outer};
  s.lidar.extrinsic.p_I_X = Eigen::Vector3d(0.0, 0.0, 0.3);
  s.lidar.extrinsic.q_I_X = from_rpy_deg(Eigen::Vector3d(1.0, -1.5, 0.5));
  s.uwb.extrinsic.p_I_X = Eigen::Vector3d(0.0, 0.0, 0.5);
  s.wheel.extrinsic.p_I_X = Eigen::Vector3d(-0.2, 0.0, -0.35);
  s.uwb.anchors = {{100, {11.376, 1.694, 2.249}},
                   {101, {16.678, 1.769, 2.247}},
                   {102, {16.550, -1.453, 2.224}},
                   {103, {11.510, -1.532, 0.115}}};
  return s;
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(source + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  Scenario s = default_scenario();
  if (!root || root.IsNull()) return s;
  Reader r(root, source, "");
  r.get("name", s.name);
  r.get("description", s.description);
  r.get("seed", s.seed);
  r.get_nonneg("t0", s.t0);
  r.get_nonneg("duration", s.duration);
  r.get("noise_free", s.noise_free);
  read_tunnel(r, s.tunnel);
  read_motion(r, s.motion);
  read_lidar(r, s.lidar);
  read_imu(r, s.imu);
  read_wheel(r, s.wheel);
  read_uwb(r, s.uwb);
  read_faults(r, s.faults);
  r.finish();
  return s;
}

Scenario load_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError("cannot read scenario file " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  Scenario s = parse_scenario(ss.str(), path);
  if (s.name == "default" && fs::path(path).stem() != "default") s.name = fs::path(path).stem().string();
  return s;
}

std::vector<std::string> scenario_dirs(const std::string& exe_path) {
  std::vector<std::string> dirs;
#ifdef LIUW_SOURCE_DIR
  dirs.push_back(std::string(LIUW_SOURCE_DIR) + "/scenarios");
#endif
  if (!exe_path.empty()) {
    std::error_code ec;
    const fs::path exe = fs::weakly_canonical(fs::path(exe_path), ec);
    if (!ec) dirs.push_back((exe.parent_path().parent_path() / "share" / "liuw" / "scenarios").string());
  }
  return dirs;
}

std::vector<std::string> list_scenarios(const std::string& exe_path) {
  std::set<std::string> names;
  for (const std::string& d : scenario_dirs(exe_path)) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(d, ec)) {
      if (e.path().extension() == ".yaml") names.insert(e.path().stem().string());
    }
  }
  return {names.begin(), names.end()};
}

std::string resolve_scenario(const std::string& name_or_path, const std::string& exe_path) {
  std::error_code ec;
  if (fs::is_regular_file(name_or_path, ec)) return name_or_path;
  for (const std::string& d : scenario_dirs(exe_path)) {
    const fs::path p = fs::path(d) / (name_or_path + ".yaml");
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  throw ScenarioError("no scenario file or shipped scenario named '" + name_or_path + "' (see liuw sim --list)");
}

}  // namespace liuw::sim
