// Range and consistency checks of a Config: the checking visitor of the key table (each number against its
// interval, strings that must not be empty), then the rules that join keys. Each failure names the full key (and
// its line when the config came from parse_config).
#include <cmath>
#include <set>
#include <string>

#include "config_internal.hpp"
#include "config_table.hpp"
#include "liuw/core/uwb_zones.hpp"
#include "liuw/io/config_yaml.hpp"

namespace liuw::io::detail {
namespace {

class Checker {
 public:
  Checker(const std::string& source, const KeyLines* lines) : source_(source), lines_(lines) {}

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    config_fail(source_, line(key), key, why);
  }

  // The visitor of the key table.
  template <class F>
  void section(const char* key, const char*, F&& body) {
    path_.push_back(key);
    body();
    path_.pop_back();
  }
  void number(const char* key, const double& v, const Spec& spec, const char*) const { check(full(key), v, spec); }
  void number(const char* key, const std::optional<double>& v, const Spec& spec, const char*) const {
    if (v) check(full(key), *v, spec);
  }
  template <class I>
  void integer(const char* key, const I& v, const Spec& spec, const char*) const {
    check(full(key), static_cast<double>(v), spec);
  }
  void flag(const char*, const bool&, const char*) const {}
  void text(const char* key, const std::string& v, const Spec& spec, const char*) const {
    if (spec.non_empty && v.empty()) fail(full(key), "must not be empty");
  }
  void vec3(const char* key, const Eigen::Vector3d& v, const Spec& spec, const char*) const {
    for (int i = 0; i < 3; ++i) check(full(key) + "[" + std::to_string(i) + "]", v[i], spec);
  }
  void vec3(const char* key, const std::optional<Eigen::Vector3d>& v, const Spec& spec, const char* doc) const {
    if (v) vec3(key, *v, spec, doc);
  }
  void numbers(const char* key, const std::vector<double>& v, const Spec& spec, const char*) const {
    for (size_t i = 0; i < v.size(); ++i) check(full(key) + "[" + std::to_string(i) + "]", v[i], spec);
  }
  void rotation(const Eigen::Quaterniond& q, const char*) const {
    if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-6) fail(full("quaternion_xyzw"), "must be a unit quaternion");
  }
  template <class E>
  void choice(const char*, const E&, const Choices<E>&, const char*) const {}
  template <class T, class F>
  void list(const char* key, const std::vector<T>& items, const char*, F&& item) {
    for (size_t i = 0; i < items.size(); ++i) {
      path_.push_back(std::string(key) + "[" + std::to_string(i) + "]");
      item(*this, items[i]);
      path_.pop_back();
    }
  }

 private:
  std::string full(const std::string& key) const {
    std::string s;
    for (const auto& p : path_) s += (s.empty() ? "" : ".") + p;
    return s.empty() ? key : s + "." + key;
  }
  void check(const std::string& key, double v, const Spec& spec) const {
    const std::string why = spec.check(v);
    if (!why.empty()) fail(key, why);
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
  std::vector<std::string> path_;
};

/// The UWB zones (uwb_zones.hpp): one form only, every anchor in a zone, the margin inside every sphere.
void check_zones(const Checker& k, const Config& c) {
  const UwbConfig& u = c.uwb;
  if (!u.zones.empty() && (u.sphere_center || u.sphere_radius)) {
    k.fail(u.sphere_center ? "uwb.sphere_center" : "uwb.sphere_radius",
           "give either uwb.zones or the one-zone sphere_center / sphere_radius, not both");
  }
  const std::vector<UwbZone> zones = uwb_zones(u);
  const std::vector<int> of = anchor_zones(u, zones);
  for (size_t i = 0; i < u.anchors.size(); ++i) {
    const std::string key = "uwb.anchors[" + std::to_string(i) + "]";
    if (u.anchors[i].zone > static_cast<int>(zones.size())) {
      k.fail(key + ".zone", "zone " + std::to_string(u.anchors[i].zone) + " does not exist (" +
                                std::to_string(zones.size()) + (zones.size() == 1 ? " zone)" : " zones)"));
    } else if (of[i] < 0) {
      k.fail(key, "anchor " + std::to_string(u.anchors[i].id) +
                      " lies in no zone's sphere: name its zone with zone: k (1-based)");
    }
  }
  for (size_t z = 0; z < zones.size(); ++z) {
    if (c.modes.sphere_margin >= zones[z].radius) {
      k.fail("modes.sphere_margin", u.zones.empty() ? std::string("must be smaller than uwb.sphere_radius")
                                                    : "must be smaller than uwb.zones[" + std::to_string(z) +
                                                          "].radius");
      break;
    }
  }
}

/// The rules that join keys.
void check_consistency(const Checker& k, const Config& c) {
  if (c.lidar.max_range <= c.lidar.blind) k.fail("lidar.max_range", "must be greater than lidar.blind");
  std::set<int> ids;
  for (size_t i = 0; i < c.uwb.anchors.size(); ++i) {
    if (!ids.insert(c.uwb.anchors[i].id).second) {
      k.fail("uwb.anchors[" + std::to_string(i) + "].id", "duplicate anchor id " + std::to_string(c.uwb.anchors[i].id));
    }
  }
  if (c.uwb.enabled && c.uwb.measurement != UwbMeasurement::kPosition && c.uwb.anchors.empty()) {
    k.fail("uwb.anchors", std::string("uwb.enabled with measurement \"") +
                              choice_name(c.uwb.measurement, uwb_measurements()) +
                              "\" needs anchors (or set uwb.enabled: false)");
  }
  if (c.wheel.slip_detect && c.wheel.forward_delay > 0.0 && c.wheel.fuse_in != WheelFusion::kLiw) {
    k.fail("wheel.forward_delay", "with wheel.slip_detect needs wheel.fuse_in: liw: the detector's warm-up and its "
                                  "delayed forward speeds are built for a wheel fused in LIW only (with always, "
                                  "long_tunnel seed 11 diverged; forward_delay: 0, the default, works with both: "
                                  "docs/robustness.md section 5)");
  }
  check_zones(k, c);
  const std::pair<const char*, const ExtrinsicConfig*> extrinsics[] = {
      {"extrinsics.T_I_L", &c.T_I_L}, {"extrinsics.T_I_U", &c.T_I_U}, {"extrinsics.T_I_W", &c.T_I_W}};
  for (const auto& [key, e] : extrinsics) {
    if (e->estimate && (e->rot_std <= 0.0 || e->pos_std <= 0.0)) {
      k.fail(std::string(key) + ".estimate", "an estimated extrinsic needs rot_std > 0 and pos_std > 0");
    }
  }
}

}  // namespace

void validate_config(const Config& c, const std::string& source, const KeyLines* lines) {
  Checker k(source, lines);
  visit_config(k, c);
  check_consistency(k, c);
}

}  // namespace liuw::io::detail
