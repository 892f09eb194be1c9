// YAML config: every field round-trips, every kind of bad input names its file, key and line.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "liuw/io/config_yaml.hpp"
#include "temp_dir.hpp"

namespace liuw::io {
namespace {

void expect_ext_eq(const ExtrinsicConfig& a, const ExtrinsicConfig& b, const char* name) {
  SCOPED_TRACE(name);
  EXPECT_EQ(a.p_I_X, b.p_I_X);
  EXPECT_EQ(a.q_I_X.coeffs(), b.q_I_X.coeffs());
  EXPECT_EQ(a.estimate, b.estimate);
  EXPECT_EQ(a.rot_std, b.rot_std);
  EXPECT_EQ(a.pos_std, b.pos_std);
}

/// Field-by-field exact equality (doubles compared with ==: the round trip must be exact).
void expect_config_eq(const Config& a, const Config& b) {
  EXPECT_EQ(a.topics.imu, b.topics.imu);
  EXPECT_EQ(a.topics.lidar, b.topics.lidar);
  EXPECT_EQ(a.topics.wheel, b.topics.wheel);
  EXPECT_EQ(a.topics.uwb_range, b.topics.uwb_range);
  EXPECT_EQ(a.topics.uwb_position, b.topics.uwb_position);
  EXPECT_EQ(a.imu.gyro_noise, b.imu.gyro_noise);
  EXPECT_EQ(a.imu.accel_noise, b.imu.accel_noise);
  EXPECT_EQ(a.imu.gyro_bias_rw, b.imu.gyro_bias_rw);
  EXPECT_EQ(a.imu.accel_bias_rw, b.imu.accel_bias_rw);
  EXPECT_EQ(a.imu.gravity, b.imu.gravity);
  EXPECT_EQ(a.imu.max_gap, b.imu.max_gap);
  EXPECT_EQ(a.init.stationary_time, b.init.stationary_time);
  EXPECT_EQ(a.init.max_accel_std, b.init.max_accel_std);
  EXPECT_EQ(a.init.has_pose, b.init.has_pose);
  EXPECT_EQ(a.init.p_G_I, b.init.p_G_I);
  EXPECT_EQ(a.init.yaw_deg, b.init.yaw_deg);
  EXPECT_EQ(a.init.pos_std, b.init.pos_std);
  EXPECT_EQ(a.init.rot_std, b.init.rot_std);
  EXPECT_EQ(a.init.yaw_std, b.init.yaw_std);
  EXPECT_EQ(a.init.vel_std, b.init.vel_std);
  EXPECT_EQ(a.init.gyro_bias_std, b.init.gyro_bias_std);
  EXPECT_EQ(a.init.accel_bias_std, b.init.accel_bias_std);
  EXPECT_EQ(a.init.gravity_std, b.init.gravity_std);
  EXPECT_EQ(a.lidar.time_policy, b.lidar.time_policy);
  EXPECT_EQ(a.lidar.scan_period, b.lidar.scan_period);
  EXPECT_EQ(a.lidar.blind, b.lidar.blind);
  EXPECT_EQ(a.lidar.max_range, b.lidar.max_range);
  EXPECT_EQ(a.lidar.point_stride, b.lidar.point_stride);
  EXPECT_EQ(a.lidar.voxel_size, b.lidar.voxel_size);
  EXPECT_EQ(a.lidar.noise_std, b.lidar.noise_std);
  EXPECT_EQ(a.lidar.num_neighbors, b.lidar.num_neighbors);
  EXPECT_EQ(a.lidar.max_neighbor_dist, b.lidar.max_neighbor_dist);
  EXPECT_EQ(a.lidar.plane_threshold, b.lidar.plane_threshold);
  EXPECT_EQ(a.lidar.max_residual, b.lidar.max_residual);
  EXPECT_EQ(a.lidar.inlier_gate, b.lidar.inlier_gate);
  EXPECT_EQ(a.lidar.kernel, b.lidar.kernel);
  EXPECT_EQ(a.lidar.kernel_scale, b.lidar.kernel_scale);
  EXPECT_EQ(a.lidar.deskew, b.lidar.deskew);
  EXPECT_EQ(a.lidar.min_matches, b.lidar.min_matches);
  EXPECT_EQ(a.map.voxel_size, b.map.voxel_size);
  EXPECT_EQ(a.map.max_points_per_voxel, b.map.max_points_per_voxel);
  EXPECT_EQ(a.map.min_point_distance, b.map.min_point_distance);
  EXPECT_EQ(a.map.local_radius, b.map.local_radius);
  EXPECT_EQ(a.map.output_resolution, b.map.output_resolution);
  EXPECT_EQ(a.iekf.max_iterations, b.iekf.max_iterations);
  EXPECT_EQ(a.iekf.convergence_eps, b.iekf.convergence_eps);
  EXPECT_EQ(a.uwb.enabled, b.uwb.enabled);
  EXPECT_EQ(a.uwb.measurement, b.uwb.measurement);
  ASSERT_EQ(a.uwb.anchors.size(), b.uwb.anchors.size());
  for (size_t i = 0; i < a.uwb.anchors.size(); ++i) {
    EXPECT_EQ(a.uwb.anchors[i].id, b.uwb.anchors[i].id);
    EXPECT_EQ(a.uwb.anchors[i].p_G, b.uwb.anchors[i].p_G);
  }
  EXPECT_EQ(a.uwb.range_std, b.uwb.range_std);
  EXPECT_EQ(a.uwb.range_bias, b.uwb.range_bias);
  EXPECT_EQ(a.uwb.position_std, b.uwb.position_std);
  EXPECT_EQ(a.uwb.gate_chi2_range, b.uwb.gate_chi2_range);
  EXPECT_EQ(a.uwb.gate_chi2_position, b.uwb.gate_chi2_position);
  EXPECT_EQ(a.uwb.sphere_center, b.uwb.sphere_center);
  EXPECT_EQ(a.uwb.sphere_radius, b.uwb.sphere_radius);
  EXPECT_EQ(a.uwb.max_age, b.uwb.max_age);
  EXPECT_EQ(a.wheel.enabled, b.wheel.enabled);
  EXPECT_EQ(a.wheel.noise_std, b.wheel.noise_std);
  EXPECT_EQ(a.wheel.fuse_in, b.wheel.fuse_in);
  EXPECT_EQ(a.wheel.estimate_scale, b.wheel.estimate_scale);
  EXPECT_EQ(a.wheel.scale_std, b.wheel.scale_std);
  EXPECT_EQ(a.wheel.scale_rw, b.wheel.scale_rw);
  EXPECT_EQ(a.wheel.min_speed_for_scale, b.wheel.min_speed_for_scale);
  EXPECT_EQ(a.wheel.max_age, b.wheel.max_age);
  EXPECT_EQ(a.degeneracy.matrix, b.degeneracy.matrix);
  EXPECT_EQ(a.degeneracy.normalization, b.degeneracy.normalization);
  EXPECT_EQ(a.degeneracy.combine, b.degeneracy.combine);
  EXPECT_EQ(a.degeneracy.threshold_p, b.degeneracy.threshold_p);
  EXPECT_EQ(a.degeneracy.threshold_r, b.degeneracy.threshold_r);
  EXPECT_EQ(a.degeneracy.project_lidar, b.degeneracy.project_lidar);
  EXPECT_EQ(a.modes.sphere_margin, b.modes.sphere_margin);
  EXPECT_EQ(a.modes.exit_ratio, b.modes.exit_ratio);
  EXPECT_EQ(a.modes.min_scans, b.modes.min_scans);
  EXPECT_EQ(a.pipeline.max_lidar_gap, b.pipeline.max_lidar_gap);
  EXPECT_EQ(a.pipeline.buffer_window, b.pipeline.buffer_window);
  EXPECT_EQ(a.pipeline.threads, b.pipeline.threads);
  expect_ext_eq(a.T_I_L, b.T_I_L, "T_I_L");
  expect_ext_eq(a.T_I_U, b.T_I_U, "T_I_U");
  expect_ext_eq(a.T_I_W, b.T_I_W, "T_I_W");
}

/// A config in which every field differs from its default.
Config non_default_config() {
  Config c;
  c.topics = {"/a/imu", "/b \"quoted\" lidar", "/c", "", "/e:f"};
  c.imu = {1.1e-3, 2.2e-2, 3.3e-5, 4.4e-4, 9.80665, 0.25};
  c.init.stationary_time = 2.5;
  c.init.max_accel_std = 0.3;
  c.init.has_pose = true;
  c.init.p_G_I = {1.0 / 3.0, -2.0, 1e-7};
  c.init.yaw_deg = -123.456;
  c.init.pos_std = 0.02;
  c.init.rot_std = 0.03;
  c.init.yaw_std = 0.04;
  c.init.vel_std = 0.05;
  c.init.gyro_bias_std = 0.06;
  c.init.accel_bias_std = 0.07;
  c.init.gravity_std = 0.08;
  c.lidar = {"uniform", 0.05, 0.7, 80.5, 3, 0.35, 0.021, 7, 1.9, 0.11, 0.6, false, 33, 4.5, "cauchy", 2.25};
  c.map = {0.8, 17, 0.12, 55.5, 0.15};
  c.iekf = {4, 2e-4};
  c.uwb.enabled = false;
  c.uwb.measurement = "both";
  c.uwb.anchors = {{3, {1.5, 2.5, 3.5}}, {17, {-1e3, 0.1, 0.2}}};
  c.uwb.range_std = 0.07;
  c.uwb.range_bias = -0.03;
  c.uwb.position_std = 0.2;
  c.uwb.gate_chi2_range = 3.84;
  c.uwb.gate_chi2_position = 7.81;
  c.uwb.sphere_center = {10.0, -20.0, 0.5};
  c.uwb.sphere_radius = 18.0;
  c.uwb.max_age = 0.3;
  c.wheel = {false, {0.1, 0.03, 0.04}, "always", false, 0.02, 3e-4, 0.3, 0.15};
  c.degeneracy.matrix = "B";
  c.degeneracy.normalization = "none";
  c.degeneracy.combine = "and";
  c.degeneracy.threshold_p = 0.07;
  c.degeneracy.threshold_r = 0.004;
  c.degeneracy.project_lidar = false;
  c.modes = {0.7, 0.4, 5};
  c.pipeline = {0.4, 2.0, 2};
  c.T_I_L.p_I_X = {0.1, 0.2, 0.3};
  c.T_I_L.q_I_X = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  c.T_I_L.estimate = true;
  c.T_I_L.rot_std = 0.02;
  c.T_I_L.pos_std = 0.03;
  c.T_I_U.p_I_X = {-0.5, 0.0, 1.2};
  c.T_I_U.q_I_X = Eigen::Quaterniond(0.0, 0.0, 0.0, 1.0);
  c.T_I_W.p_I_X = {0.0, 0.0, -0.4};
  c.T_I_W.q_I_X = Eigen::Quaterniond(Eigen::AngleAxisd(-1.0, Eigen::Vector3d::UnitZ()));
  c.T_I_W.pos_std = 0.5;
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
  const Config c = parse_config(kNoUwb);
  Config expected;
  expected.uwb.enabled = false;
  expect_config_eq(c, expected);
}

TEST(ConfigYaml, RoundTripOfNonDefaultConfigIsExact) {
  const Config c = non_default_config();
  const std::string text = to_yaml(c);
  const Config back = parse_config(text, "roundtrip.yaml");
  expect_config_eq(back, c);
  EXPECT_EQ(to_yaml(back), text);
}

TEST(ConfigYaml, RoundTripOfDefaultsWithoutPoseKeepsHasPoseFalse) {
  Config c;
  c.uwb.enabled = false;
  const Config back = parse_config(to_yaml(c));
  EXPECT_FALSE(back.init.has_pose);
  expect_config_eq(back, c);
}

TEST(ConfigYaml, SaveAndLoadThroughAFile) {
  test::TempDir dir;
  const Config c = non_default_config();
  save_config(c, dir.file("c.yaml"));
  expect_config_eq(load_config(dir.file("c.yaml")), c);
}

TEST(ConfigYaml, ReadsSectionsAnchorsAndPose) {
  const Config c = parse_config(
      "topics: {imu: /x/imu}\n"
      "init:\n  p_G_I: [1, 2, 3]\n"
      "uwb:\n  anchors:\n    - {id: 4, position: [1.0, 2.0, 3.0]}\n    - id: 9\n      position: [-1, -2, -3]\n"
      "iekf: {max_iterations: 8}\n");
  EXPECT_EQ(c.topics.imu, "/x/imu");
  EXPECT_EQ(c.topics.lidar, TopicsConfig{}.lidar);
  EXPECT_TRUE(c.init.has_pose);
  EXPECT_EQ(c.init.p_G_I, Eigen::Vector3d(1, 2, 3));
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
               {"bad.yaml:4:", "degeneracy.combine", "\"xor\"", "\"or\", \"and\", \"translation\""});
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

TEST(ConfigYaml, EveryKeyOfConfigHppIsWrittenAndRead) {
  const auto sections = keys_in_config_hpp();
  ASSERT_GE(sections.size(), 14u);  // 11 sections and 3 extrinsics
  Config c;
  c.init.has_pose = true;  // so that init.p_G_I is written
  c.uwb.anchors = {{1, {0, 0, 0}}};
  const YAML::Node root = YAML::Load(to_yaml(c));
  ASSERT_TRUE(root.IsMap());
  size_t checked = 0;
  for (const auto& [section, keys] : sections) {
    YAML::Node node = YAML::Clone(root);
    std::stringstream path(section);
    for (std::string part; std::getline(path, part, '.');) node.reset(node[part]);  // operator= would assign
    ASSERT_TRUE(node.IsMap()) << section;
    for (std::string key : keys) {
      if (key == "rpy_deg") key = "quaternion_xyzw";  // rotations are written as quaternions
      EXPECT_TRUE(node[key].IsDefined()) << section << "." << key << " is in config.hpp but not in to_yaml";
      ++checked;
    }
  }
  EXPECT_GE(checked, 85u);  // 89 keys when written; a sanity check of the regexes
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
