#include "liuw/sim/scenario.hpp"

#include "liuw/io/yaml_fields.hpp"
#include "liuw/sim/random.hpp"
#include "liuw/sim/roughness.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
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

/// Every key of a scenario file (the same YAML machinery as the configuration: io/yaml_fields.hpp).
template <class V>
void visit_extrinsic(V& v, Extrinsic& e) {
  v.vec3("translation", e.p_I_X, io::any("m"), "p_I_X");
  v.rotation(e.q_I_X, "R_I_X");
}

template <class V>
void visit_window(V& v, TimeWindow& w) {
  v.number("t_begin", w.t_begin, io::non_negative("s"), "start, from the first sample");
  v.number("t_end", w.t_end, io::non_negative("s"), "end (> t_begin)");
}

template <class V>
void visit_anchor(V& v, Anchor& a) {
  v.integer("id", a.id, io::required(io::any()), "");
  v.vec3("position", a.p_G, io::required(io::any("m")), "");
  v.number("bias", a.bias, io::any("m"), "this anchor's true range offset (absent: uwb.range_bias)");
}

template <class V>
void visit_scenario(V& v, Scenario& s) {
  using io::any, io::non_negative, io::positive, io::required;
  v.text("name", s.name, any(), "scenario name");
  v.text("description", s.description, any(), "one line");
  v.integer("seed", s.seed, any(), "random seed");
  v.number("t0", s.t0, non_negative("s"), "ROS time of the first sample");
  v.number("duration", s.duration, non_negative("s"), "cut the data after this many seconds (0: whole drive)");
  v.integer("control_points", s.control_points, io::at_least(2), "total-station points along the drive");
  v.flag("noise_free", s.noise_free, "all noise, biases, dropouts, outliers and scale errors off");
  v.section("tunnel", "", [&] {
    TunnelSpec& t = s.tunnel;
    v.number("width", t.width, positive("m"), "");
    v.number("height", t.height, positive("m"), "");
    v.vec3("start", t.start, any("m"), "");
    v.number("heading_deg", t.heading_deg, any("deg"), "");
    v.flag("back_wall", t.back_wall, "");
    v.flag("end_wall", t.end_wall, "");
    v.list("segments", t.segments, "", [](V& r, SegmentSpec& g) {
      r.text("type", g.type, io::any(), "straight or arc");
      r.number("length", g.length, io::any("m"), "straight: length");
      r.number("radius", g.radius, io::any("m"), "arc: centreline radius");
      r.number("angle_deg", g.angle_deg, io::any("deg"), "arc: signed turn, + = left");
      r.number("grade", g.grade, io::any(), "straight: dz/ds of the floor");
      r.flag("pipe", g.pipe, "straight: a pipe along the right wall");
    });
    v.list("structure", t.structure, "", [](V& r, StructureZone& z) {
      r.integer("segment", z.segment, io::at_least(0), "");
      r.number("s_begin", z.s_begin, non_negative("m"), "");
      r.number("s_end", z.s_end, non_negative("m"), "");
      r.number("arch_spacing", z.arch_spacing, non_negative("m"), "");
      r.number("cabinet_spacing", z.cabinet_spacing, non_negative("m"), "");
      r.number("prop_spacing", z.prop_spacing, non_negative("m"), "");
      r.number("niche_spacing", z.niche_spacing, non_negative("m"), "");
      r.numbers("crosscuts", z.crosscuts, non_negative("m"), "");
    });
  });
  v.section("motion", "", [&] {
    MotionSpec& m = s.motion;
    v.vec3("p_G_I", m.p_G_I, any("m"), "");
    v.number("speed", m.speed, positive("m/s"), "");
    v.number("still_start", m.still_start, non_negative("s"), "");
    v.number("still_end", m.still_end, non_negative("s"), "");
    v.number("accel_time", m.accel_time, positive("s"), "");
    v.number("travel", m.travel, non_negative("m"), "");
    v.number("turn_transition", m.turn_transition, positive("m"), "");
    v.number("roll_amp_deg", m.roll_amp_deg, non_negative("deg"), "");
    v.number("pitch_amp_deg", m.pitch_amp_deg, non_negative("deg"), "");
    v.number("bump_wavelength", m.bump_wavelength, positive("m"), "");
  });
  v.section("lidar", "", [&] {
    LidarSpec& l = s.lidar;
    v.text("layout", l.layout, any(), "robosense or velodyne");
    v.number("rate", l.rate, positive("Hz"), "");
    v.number("azimuth_step_deg", l.azimuth_step_deg, positive("deg"), "");
    v.number("range_noise", l.range_noise, non_negative("m"), "");
    v.number("roughness", l.roughness, non_negative("m"), "std of every surface's deviation along its normal");
    v.number("roughness_scale", l.roughness_scale, io::at_least(SurfaceRoughness::kMinScale, "m"), "the roughness's correlation length");
    v.number("dropout", l.dropout, non_negative(), "");
    v.number("min_range", l.min_range, non_negative("m"), "");
    v.number("dust_cap", l.dust_cap, positive("m"), "");
    v.number("extinction", l.extinction, non_negative("1/m"), "");
    v.number("ref_reflectivity", l.ref_reflectivity, positive(), "");
    v.number("ref_range", l.ref_range, positive("m"), "");
    v.section("extrinsic", "", [&] { visit_extrinsic(v, l.extrinsic); });
  });
  v.section("imu", "", [&] {
    ImuSpec& m = s.imu;
    v.number("rate", m.rate, positive("Hz"), "");
    v.number("gyro_noise", m.gyro_noise, non_negative(), "");
    v.number("accel_noise", m.accel_noise, non_negative(), "");
    v.number("gyro_bias_rw", m.gyro_bias_rw, non_negative(), "");
    v.number("accel_bias_rw", m.accel_bias_rw, non_negative(), "");
    v.vec3("gyro_bias", m.gyro_bias, any("rad/s"), "");
    v.vec3("accel_bias", m.accel_bias, any("m/s^2"), "");
    v.number("gravity", m.gravity, positive("m/s^2"), "");
  });
  v.section("prior", "", [&] {
    PriorSpec& p = s.prior;
    v.number("pos_std", p.pos_std, non_negative("m"), "");
    v.number("yaw_std_deg", p.yaw_std_deg, non_negative("deg"), "");
    v.number("gyro_bias_std", p.gyro_bias_std, non_negative("rad/s"), "");
    v.number("accel_bias_std", p.accel_bias_std, non_negative("m/s^2"), "");
  });
  v.section("wheel", "", [&] {
    WheelSpec& w = s.wheel;
    v.number("rate", w.rate, positive("Hz"), "");
    v.number("scale_error", w.scale_error, any(), "");
    v.number("speed_noise", w.speed_noise, non_negative("m/s"), "");
    v.number("speed_noise_per_speed", w.speed_noise_per_speed, non_negative(), "");
    v.number("yaw_rate_noise", w.yaw_rate_noise, non_negative("rad/s"), "");
    v.list("slip_zones", w.slip_zones, "", [](V& r, SlipZone& z) {
      r.number("d_begin", z.d_begin, non_negative("m"), "");
      r.number("d_end", z.d_end, non_negative("m"), "");
      r.number("slip", z.slip, any(), "");
      r.number("ramp", z.ramp, non_negative("m"), "");
    });
    v.section("extrinsic", "", [&] { visit_extrinsic(v, w.extrinsic); });
  });
  v.section("uwb", "", [&] {
    UwbSpec& u = s.uwb;
    v.flag("enabled", u.enabled, "");
    v.list("anchors", u.anchors, "", [](V& r, Anchor& a) { visit_anchor(r, a); });
    v.integers("silent", u.silent, any(), "");
    v.vec3("sphere_center", u.sphere_center, any("m"), "");
    v.number("sphere_radius", u.sphere_radius, positive("m"), "");
    v.list("clusters", u.clusters, "", [](V& r, UwbCluster& c) {
      r.vec3("center", c.center, io::required(io::any("m")), "");
      r.number("radius", c.radius, io::positive("m"), "");
      r.list("anchors", c.anchors, "", [](V& q, Anchor& a) { visit_anchor(q, a); });
      r.number("nlos_prob", c.nlos_prob, io::non_negative(), "absent: uwb.nlos_prob");
    });
    v.number("rate", u.rate, positive("Hz"), "");
    v.number("position_rate", u.position_rate, positive("Hz"), "");
    v.number("range_std", u.range_std, non_negative("m"), "");
    v.number("range_bias", u.range_bias, any("m"), "");
    v.number("nlos_prob", u.nlos_prob, non_negative(), "");
    v.number("nlos_min", u.nlos_min, non_negative("m"), "");
    v.number("nlos_max", u.nlos_max, non_negative("m"), "");
    v.section("extrinsic", "", [&] { visit_extrinsic(v, u.extrinsic); });
  });
  v.section("faults", "", [&] {
    FaultSpec& f = s.faults;
    v.list("lidar_blackout", f.lidar_blackout, "", [](V& r, TimeWindow& w) { visit_window(r, w); });
    v.list("imu_gap", f.imu_gap, "", [](V& r, TimeWindow& w) { visit_window(r, w); });
    v.list("uwb_dropout", f.uwb_dropout, "", [](V& r, FaultSpec::AnchorDropout& d) {
      visit_window(r, d.window);
      r.integer("anchor", d.anchor, any(), "-1: all anchors");
    });
    v.list("uwb_nlos_burst", f.uwb_nlos_burst, "", [](V& r, FaultSpec::NlosBurst& b) {
      visit_window(r, b.window);
      r.number("prob", b.prob, non_negative(), "");
    });
    v.list("wheel_slip", f.wheel_slip, "", [](V& r, FaultSpec::SlipWindow& w) {
      visit_window(r, w.window);
      r.number("slip", w.slip, any(), "");
    });
    v.list("wheel_stuck", f.wheel_stuck, "", [](V& r, TimeWindow& w) { visit_window(r, w); });
  });
}

/// Every cluster has anchors, and every anchor id is given once over all clusters.
template <class Fail>
void check_anchors(const UwbSpec& u, const Fail& fail) {
  std::map<int, std::string> seen;  // id -> key of its first anchor
  auto check = [&](const std::vector<Anchor>& anchors, const std::string& key) {
    for (size_t i = 0; i < anchors.size(); ++i) {
      const std::string item = key + "[" + std::to_string(i) + "]";
      const auto [it, fresh] = seen.emplace(anchors[i].id, item);
      if (!fresh) fail(item + ".id", "anchor id " + std::to_string(anchors[i].id) + " is also " + it->second + "'s");
    }
  };
  check(u.anchors, "uwb.anchors");
  for (size_t k = 0; k < u.clusters.size(); ++k) {
    const std::string key = "uwb.clusters[" + std::to_string(k) + "].anchors";
    if (u.clusters[k].anchors.empty()) fail(key, "a cluster needs at least one anchor");
    check(u.clusters[k].anchors, key);
  }
}

/// The rules a field's range cannot say: named kinds, ordered windows, unique anchor ids.
void check_scenario(const Scenario& s, const io::KeyLines& lines, const std::string& source) {
  auto fail = [&](const std::string& key, const std::string& why) {
    // The key's line, else (a key left out) the line of the nearest enclosing key that is given.
    std::string at = key;
    auto it = lines.find(at);
    while (it == lines.end() && at.find('.') != std::string::npos) it = lines.find(at.erase(at.rfind('.')));
    io::config_fail(source, it == lines.end() ? 0 : it->second, key, why);
  };
  if (s.lidar.layout != "robosense" && s.lidar.layout != "velodyne") fail("lidar.layout", "must be robosense or velodyne");
  for (size_t i = 0; i < s.tunnel.segments.size(); ++i) {
    const SegmentSpec& g = s.tunnel.segments[i];
    const std::string key = "tunnel.segments[" + std::to_string(i) + "]";
    if (g.type != "straight" && g.type != "arc") fail(key + ".type", "must be straight or arc");
    if (g.type == "straight" && !(g.length > 0.0)) fail(key + ".length", "must be > 0");
    if (g.type == "arc" && !(g.radius > 0.0)) fail(key + ".radius", "must be > 0");
  }
  auto windows = [&](const std::string& key, const auto& list, auto window_of) {
    for (size_t i = 0; i < list.size(); ++i) {
      const TimeWindow& w = window_of(list[i]);
      if (!(w.t_end > w.t_begin)) fail("faults." + key + "[" + std::to_string(i) + "].t_end", "must be > t_begin");
    }
  };
  check_anchors(s.uwb, fail);
  const auto self = [](const TimeWindow& w) -> const TimeWindow& { return w; };
  windows("lidar_blackout", s.faults.lidar_blackout, self);
  windows("imu_gap", s.faults.imu_gap, self);
  windows("wheel_stuck", s.faults.wheel_stuck, self);
  windows("uwb_dropout", s.faults.uwb_dropout, [](const auto& d) -> const TimeWindow& { return d.window; });
  windows("uwb_nlos_burst", s.faults.uwb_nlos_burst, [](const auto& d) -> const TimeWindow& { return d.window; });
  windows("wheel_slip", s.faults.wheel_slip, [](const auto& d) -> const TimeWindow& { return d.window; });
}

}  // namespace

StartTruth draw_start(const Scenario& sc) {
  StartTruth st;
  if (sc.noise_free) return st;
  Rng rng(derive_seed(sc.seed, Stream::kStart));
  std::normal_distribution<double> g(0.0, 1.0);
  auto v3 = [&](double s) { return Eigen::Vector3d(s * g(rng), s * g(rng), s * g(rng)); };
  st.gyro_bias = sc.imu.gyro_bias + v3(sc.prior.gyro_bias_std);
  st.accel_bias = sc.imu.accel_bias + v3(sc.prior.accel_bias_std);
  st.position_error = v3(sc.prior.pos_std);
  st.yaw_error_deg = sc.prior.yaw_std_deg * g(rng);
  return st;
}

std::vector<UwbCluster> uwb_clusters(const UwbSpec& u) {
  std::vector<UwbCluster> out;
  if (!u.anchors.empty()) out.push_back({u.sphere_center, u.sphere_radius, u.anchors, u.nlos_prob});
  for (UwbCluster c : u.clusters) {
    c.nlos_prob = c.nlos_prob.value_or(u.nlos_prob);
    out.push_back(std::move(c));
  }
  return out;
}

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
  s.uwb.anchors = {{100, {11.376, 1.694, 2.249}, 0, std::nullopt},
                   {101, {16.678, 1.769, 2.247}, 0, std::nullopt},
                   {102, {16.550, -1.453, 2.224}, 0, std::nullopt},
                   {103, {11.510, -1.532, 0.115}, 0, std::nullopt}};
  return s;
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  Scenario s = default_scenario();
  try {
    io::YamlReader reader(yaml_text, source);
    visit_scenario(reader, s);
    reader.finish();
    check_scenario(s, reader.lines(), source);
  } catch (const std::exception& e) {  // io::ConfigError and any yaml-cpp error
    throw ScenarioError(e.what());
  }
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
