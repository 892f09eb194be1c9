// YAML config: every field round-trips, every kind of bad input names its file, key and line.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "config_table.hpp"
#include "liuw/io/config_yaml.hpp"
#include "temp_dir.hpp"

namespace liuw::io {
namespace {

/// Every key of the table as its full path, in table order (a visitor of io/src/config_table.hpp); a list counts as
/// the keys of its items.
class KeyCollector {
 public:
  std::vector<std::string> keys;
  template <class F>
  void section(const char* key, const char*, F&& body) {
    path_.push_back(key);
    body();
    path_.pop_back();
  }
  template <class T>
  void number(const char* key, const T&, const Spec&, const char*) { add(key); }
  template <class T>
  void integer(const char* key, const T&, const Spec&, const char*) { add(key); }
  void flag(const char* key, const bool&, const char*) { add(key); }
  void text(const char* key, const std::string&, const Spec&, const char*) { add(key); }
  template <class T>
  void vec3(const char* key, const T&, const Spec&, const char*) { add(key); }
  void numbers(const char* key, const std::vector<double>&, const Spec&, const char*) { add(key); }
  void rotation(const Eigen::Quaterniond&, const char*) { add("quaternion_xyzw"); }
  template <class E>
  void choice(const char* key, const E&, const Choices<E>&, const char*) { add(key); }
  template <class T, class F>
  void list(const char* key, const std::vector<T>& items, const char*, F&& item) {
    for (size_t i = 0; i < items.size(); ++i) {
      path_.push_back(std::string(key) + "[" + std::to_string(i) + "]");
      item(*this, items[i]);
      path_.pop_back();
    }
  }

 private:
  void add(const std::string& key) {
    std::string s;
    for (const auto& p : path_) s += p + ".";
    keys.push_back(s + key);
  }
  std::vector<std::string> path_;
};

/// Changes the `target`-th field of the table (KeyCollector's order) to a valid value other than its current one.
class Mutator {
 public:
  explicit Mutator(size_t target) : target_(target) {}
  template <class F>
  void section(const char*, const char*, F&& body) { body(); }
  void number(const char*, double& v, const Spec& s, const char*) {
    if (hit()) v = other(v, s);
  }
  void number(const char*, std::optional<double>& v, const Spec& s, const char*) {
    if (hit()) v = v ? other(*v, s) : other(0.0, s);
  }
  template <class I>
  void integer(const char*, I& v, const Spec& s, const char*) {
    if (hit()) v = static_cast<I>(v + 1 <= s.hi ? v + 1 : v - 1);
  }
  void flag(const char*, bool& v, const char*) {
    if (hit()) v = !v;
  }
  void text(const char*, std::string& v, const Spec&, const char*) {
    if (hit()) v += "/x \"y\"";
  }
  void vec3(const char*, Eigen::Vector3d& v, const Spec& s, const char*) {
    if (hit())
      for (int i = 0; i < 3; ++i) v[i] = other(v[i] + 0.1 * i, s);
  }
  void vec3(const char*, std::optional<Eigen::Vector3d>& v, const Spec& s, const char*) {
    if (hit()) v = Eigen::Vector3d(other(1.0 / 3.0, s), other(-2.0, s), other(1e-7, s));
  }
  void numbers(const char*, std::vector<double>& v, const Spec& s, const char*) {
    if (hit()) v.push_back(other(0.5, s));
  }
  void rotation(Eigen::Quaterniond& q, const char*) {
    if (hit()) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  }
  template <class E>
  void choice(const char*, E& v, const Choices<E>& choices, const char*) {
    if (!hit()) return;
    for (size_t i = 0; i < choices.size(); ++i)
      if (choices[i].value == v) {
        v = choices[(i + 1) % choices.size()].value;
        return;
      }
  }
  template <class T, class F>
  void list(const char*, std::vector<T>& items, const char*, F&& item) {
    for (T& t : items) item(*this, t);  // the fields of each item
  }

 private:
  bool hit() { return counter_++ == target_; }
  /// A value allowed by s that is not v.
  static double other(double v, const Spec& s) {
    const bool lo = std::isfinite(s.lo), hi = std::isfinite(s.hi);
    double w = (lo && hi) ? s.lo + 0.37 * (s.hi - s.lo) : (lo ? std::max(v, s.lo) + 1.25 : v + 1.25);
    if (w == v) w = s.lo + 0.61 * (s.hi - s.lo);
    return w;
  }
  size_t target_;
  size_t counter_ = 0;
};

/// A config that validates: the defaults with one anchor (and a wheel.forward_delay).
Config base_config() {
  Config c;
  c.wheel.slip_detect = false;  // so that wheel.forward_delay and wheel.fuse_in may be flipped alone
  c.uwb.anchors = {{1, {0.5, -1.5, 2.25}, 0, std::nullopt}};
  return c;
}

/// Runs parse_config on `text`, expecting a ConfigError whose message contains every one of `parts`.
void expect_error(const std::string& text, std::initializer_list<std::string> parts) {
  try {
    parse_config(text, "bad.yaml");
    ADD_FAILURE() << "no ConfigError for:\n" << text;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    for (const auto& part : parts) EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
  }
}

const char* kNoUwb = "uwb:\n  enabled: false\n";

TEST(ConfigYaml, EmptyTextGivesDefaultsWhenUwbDisabled) {
  Config expected;
  expected.uwb.enabled = false;
  EXPECT_EQ(to_yaml(parse_config(kNoUwb)), to_yaml(expected));
}

// Field by field, from the key table itself: each key changed alone is written, read back exactly, and is a key of
// the written YAML at its full path.
TEST(ConfigYaml, EveryKeyOfTheTableRoundTripsExactly) {
  const Config base = base_config();
  KeyCollector keys;
  detail::visit_config(keys, base);
  ASSERT_GE(keys.keys.size(), 90u);
  const std::string base_text = to_yaml(base);
  for (size_t k = 0; k < keys.keys.size(); ++k) {
    SCOPED_TRACE(keys.keys[k]);
    Config c = base;
    Mutator m(k);
    detail::visit_config(m, c);
    const std::string text = to_yaml(c);
    EXPECT_NE(text, base_text) << "the change of this key is not written";
    Config back;
    ASSERT_NO_THROW(back = parse_config(text, "roundtrip.yaml")) << text;
    EXPECT_EQ(to_yaml(back), text) << "this key does not read back exactly";
    YAML::Node node = YAML::Load(text);
    std::stringstream path(keys.keys[k]);
    for (std::string part; std::getline(path, part, '.');) {
      const size_t br = part.find('[');
      if (br == std::string::npos) {
        node.reset(node[part]);
      } else {
        node.reset(node[part.substr(0, br)][std::stoul(part.substr(br + 1))]);
      }
      ASSERT_TRUE(node.IsDefined()) << part;
    }
  }
}

// wheel.slip_detect (the default) fuses the forward speed at once with either fuse_in; with a forward_delay it needs
// fuse_in: liw (the delayed rows were built for a wheel fused in LIW only).
TEST(ConfigYaml, ForwardDelayWithSlipDetectNeedsFuseInLiw) {
  expect_error(std::string(kNoUwb) + "wheel:\n  forward_delay: 2.0\n", {"bad.yaml", "wheel.forward_delay", "fuse_in: liw"});
  EXPECT_NO_THROW(parse_config(std::string(kNoUwb) + "wheel:\n  forward_delay: 2.0\n  fuse_in: liw\n"));
  EXPECT_NO_THROW(parse_config(std::string(kNoUwb) + "wheel:\n  forward_delay: 2.0\n  slip_detect: false\n"));
  EXPECT_NO_THROW(parse_config(std::string(kNoUwb) + "wheel:\n  fuse_in: liw\n"));
  EXPECT_TRUE(parse_config(kNoUwb).wheel.slip_detect) << "the default";
}

TEST(ConfigYaml, AbsentOptionalKeysStayAbsent) {
  Config c = base_config();
  const std::string text = to_yaml(c);
  EXPECT_EQ(text.find("p_G_I"), std::string::npos);
  EXPECT_EQ(text.find("yaw_deg"), std::string::npos);
  const Config back = parse_config(text);
  EXPECT_FALSE(back.init.p_G_I.has_value());
  EXPECT_FALSE(back.init.yaw_deg.has_value());
}

TEST(ConfigYaml, SaveAndLoadThroughAFile) {
  test::TempDir dir;
  Config c = base_config();
  c.init.p_G_I = Eigen::Vector3d(1.0 / 3.0, -2.0, 1e-7);
  c.lidar.kernel = RobustKernel::kCauchy;
  save_config(c, dir.file("c.yaml"));
  EXPECT_EQ(to_yaml(load_config(dir.file("c.yaml"))), to_yaml(c));
}

// docs/config.md carries the reference generated from the table (`liuw config --markdown`) between its markers.
TEST(ConfigYaml, DocsCarryTheGeneratedReference) {
  std::ifstream in(std::string(LIUW_SOURCE_DIR) + "/docs/config.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::string begin = "<!-- BEGIN GENERATED: liuw config --markdown -->\n";
  const std::string end = "<!-- END GENERATED -->";
  const size_t b = doc.find(begin), e = doc.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  EXPECT_EQ(doc.substr(b + begin.size(), e - b - begin.size()), config_reference_markdown())
      << "docs/config.md is stale: regenerate its reference with `liuw config --markdown`";
}

TEST(ConfigYaml, ReadsSectionsAnchorsAndPose) {
  const Config c = parse_config(
      "topics: {imu: /x/imu}\n"
      "init:\n  p_G_I: [1, 2, 3]\n"
      "uwb:\n  anchors:\n    - {id: 4, position: [1.0, 2.0, 3.0]}\n    - id: 9\n      position: [-1, -2, -3]\n"
      "iekf: {max_iterations: 8}\n");
  EXPECT_EQ(c.topics.imu, "/x/imu");
  EXPECT_EQ(c.topics.lidar, TopicsConfig{}.lidar);
  ASSERT_TRUE(c.init.p_G_I.has_value());
  EXPECT_EQ(*c.init.p_G_I, Eigen::Vector3d(1, 2, 3));
  ASSERT_EQ(c.uwb.anchors.size(), 2u);
  EXPECT_EQ(c.uwb.anchors[1].id, 9);
  EXPECT_EQ(c.uwb.anchors[1].p_G, Eigen::Vector3d(-1, -2, -3));
  EXPECT_EQ(c.iekf.max_iterations, 8);
}

TEST(ConfigYaml, RpyDegreesMatchClosedForm) {
  // R = Rz(yaw) Ry(pitch) Rx(roll). yaw 90: x_L -> y_I. pitch 90: x_L -> -z_I. roll 90: y_L -> z_I.
  auto rotate = [](const std::string& rpy, const Eigen::Vector3d& v) {
    const Config c = parse_config(std::string(kNoUwb) + "extrinsics:\n  T_I_L:\n    rpy_deg: " + rpy + "\n");
    return Eigen::Vector3d(c.T_I_L.q_I_X * v);
  };
  EXPECT_LT((rotate("[0, 0, 90]", {1, 0, 0}) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  EXPECT_LT((rotate("[0, 90, 0]", {1, 0, 0}) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  EXPECT_LT((rotate("[90, 0, 0]", {0, 1, 0}) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
  // Composite: yaw applied last. rpy (90, 0, 90): y_L -(roll)-> z -(yaw)-> z.  x_L -> x -> y.
  EXPECT_LT((rotate("[90, 0, 90]", {0, 1, 0}) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
  EXPECT_LT((rotate("[90, 0, 90]", {1, 0, 0}) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  EXPECT_LT((rotate("[90, 0, 90]", {0, 0, 1}) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
}

TEST(ConfigYaml, QuaternionXyzwOrderAndNormalisation) {
  const Config c =
      parse_config(std::string(kNoUwb) + "extrinsics:\n  T_I_U:\n    quaternion_xyzw: [0, 0, 0.7072, 0.7072]\n");
  EXPECT_NEAR(c.T_I_U.q_I_X.norm(), 1.0, 1e-12);
  EXPECT_NEAR(c.T_I_U.q_I_X.z(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(c.T_I_U.q_I_X.w(), std::sqrt(0.5), 1e-12);
}

TEST(ConfigYaml, UnknownKeyNamesKeyAndLine) {
  expect_error("uwb:\n  enabled: false\nlidar:\n  blind: 0.3\n  voxle_size: 0.2\n",
               {"bad.yaml:5:", "lidar.voxle_size", "unknown key", "voxel_size"});
  expect_error("lidr:\n  blind: 0.3\n", {"bad.yaml:1:", "lidr", "unknown key"});
  expect_error(std::string(kNoUwb) + "extrinsics:\n  T_I_X: {}\n", {"bad.yaml:4:", "extrinsics.T_I_X"});
}

TEST(ConfigYaml, WrongTypeNamesKeyAndLine) {
  expect_error(std::string(kNoUwb) + "lidar:\n  blind: near\n", {"bad.yaml:4:", "lidar.blind", "a number"});
  expect_error(std::string(kNoUwb) + "iekf:\n  max_iterations: 2.5\n",
               {"bad.yaml:4:", "iekf.max_iterations", "integer"});
  expect_error(std::string(kNoUwb) + "lidar:\n  deskew: maybe\n", {"lidar.deskew", "true or false"});
  expect_error(std::string(kNoUwb) + "topics:\n  imu: [a, b]\n", {"topics.imu", "string"});
  expect_error(std::string(kNoUwb) + "init:\n  p_G_I: [1, 2]\n", {"bad.yaml:4:", "init.p_G_I", "3 numbers"});
  expect_error(std::string(kNoUwb) + "lidar: 3\n", {"bad.yaml:3:", "lidar", "mapping"});
  expect_error(std::string(kNoUwb) + "imu:\n  gravity: .nan\n", {"imu.gravity", "finite"});
}

TEST(ConfigYaml, OutOfRangeNamesKeyAndLine) {
  expect_error(std::string(kNoUwb) + "uwb:\n  range_std: -0.1\n", {"duplicate key"});
  expect_error("uwb:\n  enabled: false\n  range_std: -0.1\n", {"bad.yaml:3:", "uwb.range_std", "> 0"});
  expect_error(std::string(kNoUwb) + "iekf:\n  max_iterations: 0\n", {"bad.yaml:4:", "iekf.max_iterations", ">= 1"});
  expect_error(std::string(kNoUwb) + "degeneracy:\n  combine: xor\n",
               {"bad.yaml:4:", "degeneracy.combine", "\"xor\"", "\"translation\", \"or\", \"and\""});
  expect_error(std::string(kNoUwb) + "lidar:\n  time_policy: guess\n", {"lidar.time_policy", "require"});
  expect_error(std::string(kNoUwb) + "init:\n  pos_std: -1\n", {"init.pos_std", ">= 0"});
  expect_error(std::string(kNoUwb) + "wheel:\n  noise_std: [0.1, 0, 0.1]\n", {"bad.yaml:4:", "wheel.noise_std[1]"});
  expect_error(std::string(kNoUwb) + "lidar:\n  blind: 5\n  max_range: 4\n", {"lidar.max_range", "blind"});
}

TEST(ConfigYaml, AnchorErrorsNameTheAnchor) {
  const std::string head = "uwb:\n  anchors:\n    - {id: 1, position: [0, 0, 0]}\n    - {id: 2, position: [1, 0, 0]}\n";
  expect_error(head + "    - {id: 3}\n", {"bad.yaml:5:", "uwb.anchors[2].position", "missing"});
  expect_error(head + "    - {position: [1, 2, 3]}\n", {"bad.yaml:5:", "uwb.anchors[2].id", "missing"});
  expect_error(head + "    - {id: 2, position: [1, 2, 3]}\n",
               {"bad.yaml:5:", "uwb.anchors[2].id", "duplicate anchor id 2"});
  expect_error(head + "    - {id: 3, position: [1, 2, 3], z: 1}\n", {"uwb.anchors[2].z", "unknown key"});
  expect_error(head + "    - {id: 3, position: [1, 2, x]}\n", {"uwb.anchors[2].position[2]", "number"});
  expect_error("uwb:\n  enabled: true\n  measurement: ranges\n", {"uwb.anchors", "uwb.enabled: false"});
}

TEST(ConfigYaml, ZonesAnchorZonesAndBiases) {
  const std::string zones =
      "uwb:\n  zones:\n    - {center: [14, 0, 2], radius: 21}\n    - {center: [280, 0, 2], radius: 18}\n"
      "  anchors:\n    - {id: 100, position: [11, 2, 2]}\n    - {id: 200, position: [277, 2, 2], bias: 0.05}\n"
      "    - {id: 201, position: [150, 0, 2], zone: 2}\n";
  const Config c = parse_config(zones);
  ASSERT_EQ(c.uwb.zones.size(), 2u);
  EXPECT_EQ(c.uwb.zones[1].center, Eigen::Vector3d(280, 0, 2));
  EXPECT_EQ(c.uwb.zones[1].radius, 18.0);
  EXPECT_FALSE(c.uwb.anchors[0].bias.has_value());
  EXPECT_EQ(c.uwb.anchors[1].bias.value_or(0.0), 0.05);
  EXPECT_EQ(c.uwb.anchors[2].zone, 2);
  EXPECT_FALSE(c.uwb.sphere_center.has_value());
  EXPECT_EQ(to_yaml(parse_config(to_yaml(c))), to_yaml(c));
  EXPECT_EQ(to_yaml(c).find("sphere_center"), std::string::npos);  // absent keys are not written
  EXPECT_EQ(to_yaml(c).find("sphere_radius"), std::string::npos);
  // Both forms; an anchor in no sphere; a zone that does not exist; a zone without its radius; the margin.
  expect_error(zones + "  sphere_center: [0, 0, 0]\n", {"bad.yaml", "uwb.sphere_center", "not both"});
  expect_error(zones + "  sphere_radius: 20\n", {"uwb.sphere_radius", "not both"});
  expect_error(zones + "    - {id: 300, position: [150, 0, 2]}\n",
               {"bad.yaml:9:", "uwb.anchors[3]", "anchor 300 lies in no zone", "zone: k"});
  expect_error(zones + "    - {id: 300, position: [150, 0, 2], zone: 3}\n",
               {"bad.yaml:9:", "uwb.anchors[3].zone", "zone 3 does not exist (2 zones)"});
  expect_error("uwb:\n  zones:\n    - {center: [14, 0, 2]}\n  anchors:\n    - {id: 1, position: [14, 0, 2]}\n",
               {"uwb.zones[0].radius", "missing"});
  expect_error(zones + "modes: {sphere_margin: 19}\n", {"modes.sphere_margin", "uwb.zones[1].radius"});
  // The one-zone shorthand keeps every anchor, wherever it is; a second zone named there does not exist.
  const std::string one = "uwb:\n  sphere_center: [0, 0, 0]\n  anchors:\n    - {id: 1, position: [500, 0, 0]}\n";
  EXPECT_NO_THROW(parse_config(one));
  expect_error(one + "    - {id: 2, position: [0, 0, 0], zone: 2}\n", {"uwb.anchors[1].zone", "(1 zone)"});
}

TEST(ConfigYaml, ExtrinsicErrors) {
  expect_error(
      std::string(kNoUwb) + "extrinsics:\n  T_I_L:\n    rpy_deg: [0, 0, 0]\n    quaternion_xyzw: [0, 0, 0, 1]\n",
      {"bad.yaml:6:", "extrinsics.T_I_L.quaternion_xyzw", "not both"});
  expect_error(std::string(kNoUwb) + "extrinsics:\n  T_I_W:\n    quaternion_xyzw: [0, 0, 0, 2]\n",
               {"extrinsics.T_I_W.quaternion_xyzw", "unit quaternion"});
}

TEST(ConfigYaml, SyntaxErrorAndMissingFile) {
  expect_error("lidar:\n  blind: [0.3\n", {"bad.yaml:", "YAML syntax error"});
  expect_error("a: 1\na: 2\n", {"bad.yaml:2:", "a", "duplicate key"});
  test::TempDir dir;
  try {
    load_config(dir.file("absent.yaml"));
    ADD_FAILURE() << "no error for a missing file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.yaml"), std::string::npos) << e.what();
  }
}

/// Keys documented in config.hpp, as section -> keys: the "[key]" after "///<" on each member line, and the
/// section of each struct from the members of Config. Read from the header itself, so that a field added there
/// without parser support fails this test.
std::map<std::string, std::vector<std::string>> keys_in_config_hpp() {
  std::ifstream in(std::string(LIUW_SOURCE_DIR) + "/core/include/liuw/core/config.hpp");
  // struct name -> (member type, key) of each member line "<type> <name> ...; ///< ... [key] ..."
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> members;
  std::string current;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("struct ", 0) == 0 && line.find('{') != std::string::npos) {
      current = line.substr(7, line.find(' ', 7) - 7);
      continue;
    }
    if (line.rfind("};", 0) == 0) current.clear();
    const size_t semi = line.find(';'), doc = line.find("///<");
    if (current.empty() || semi == std::string::npos || doc == std::string::npos || semi > doc) continue;
    const size_t open = line.find('[', doc), close = line.find(']', open);
    if (open == std::string::npos || close == std::string::npos) continue;
    std::istringstream first(line);
    std::string type;
    first >> type;
    members[current].push_back({type, line.substr(open + 1, close - open - 1)});
  }
  std::map<std::string, std::vector<std::string>> sections;
  for (const auto& [type, section] : members["Config"]) {
    for (const auto& member : members[type]) sections[section].push_back(member.second);
  }
  return sections;
}

// A field documented in config.hpp with a [key] but missing from the key table fails here.
TEST(ConfigYaml, EveryKeyOfConfigHppIsInTheTable) {
  const auto sections = keys_in_config_hpp();
  ASSERT_GE(sections.size(), 14u);  // 11 sections and 3 extrinsics
  KeyCollector table;
  Config base = base_config();
  base.uwb.zones = {UwbZone{}};  // a list's keys are its items'
  detail::visit_config(table, base);
  const std::set<std::string> keys(table.keys.begin(), table.keys.end());
  size_t checked = 0;
  for (const auto& [section, ks] : sections) {
    for (std::string key : ks) {
      if (key == "rpy_deg") key = "quaternion_xyzw";  // rotations are written as quaternions
      const std::string full = section + "." + key;
      const auto it = keys.lower_bound(full);
      const bool found = it != keys.end() && (*it == full || it->rfind(full + "[", 0) == 0);  // a list: its items
      EXPECT_TRUE(found) << section << "." << key << " is in config.hpp but not in the table";
      ++checked;
    }
  }
  EXPECT_GE(checked, 85u);  // a sanity check of the header scan
}

TEST(ConfigYaml, ValidateConfigRejectsOutOfRangeStruct) {
  Config c;
  c.uwb.enabled = false;
  EXPECT_NO_THROW(validate_config(c));
  c.iekf.max_iterations = 0;
  EXPECT_THROW(validate_config(c, "mine"), ConfigError);
}

}  // namespace
}  // namespace liuw::io
