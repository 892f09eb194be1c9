// Scenario files: every shipped scenario loads and builds; UWB clusters; errors name the file, key and line.
#include <gtest/gtest.h>

#include "liuw/sim/scenario.hpp"
#include "liuw/sim/trajectory.hpp"
#include "liuw/sim/world.hpp"

namespace liuw::sim {
namespace {

TEST(SimScenario, ShippedScenariosLoadAndBuild) {
  const auto names = list_scenarios();
  ASSERT_GE(names.size(), 2u);
  for (const std::string& n : names) {
    SCOPED_TRACE(n);
    const Scenario sc = load_scenario(resolve_scenario(n));
    const Trajectory traj(sc);
    const World world(sc.tunnel, sc.seed);
    EXPECT_GT(traj.duration(), 10.0);
    // The whole drive stays inside the roadway.
    for (double t = 0.0; t < traj.duration(); t += 1.0) {
      EXPECT_GE(world.segment_of(traj.state(t).p_G_I), 0) << "t=" << t;
    }
  }
}

TEST(SimScenario, DefaultFileEqualsBuiltInDefaultLayout) {
  const Scenario file = load_scenario(resolve_scenario("default"));
  const Scenario code = default_scenario();
  ASSERT_EQ(file.tunnel.segments.size(), code.tunnel.segments.size());
  for (size_t i = 0; i < code.tunnel.segments.size(); ++i) {
    SCOPED_TRACE(i);
    const SegmentSpec &a = file.tunnel.segments[i], &b = code.tunnel.segments[i];
    EXPECT_EQ(a.type, b.type);
    if (a.type == "straight") {
      EXPECT_EQ(a.length, b.length);
    } else {
      EXPECT_EQ(a.radius, b.radius);
    }
    EXPECT_EQ(a.angle_deg, b.angle_deg);
    EXPECT_EQ(a.grade, b.grade);
    EXPECT_EQ(a.pipe, b.pipe);
  }
  ASSERT_EQ(file.tunnel.structure.size(), code.tunnel.structure.size());
  for (size_t i = 0; i < code.tunnel.structure.size(); ++i) {
    const StructureZone &a = file.tunnel.structure[i], &b = code.tunnel.structure[i];
    EXPECT_EQ(a.segment, b.segment);
    EXPECT_EQ(a.s_begin, b.s_begin);
    EXPECT_EQ(a.s_end, b.s_end);
    EXPECT_EQ(a.arch_spacing, b.arch_spacing);
    EXPECT_EQ(a.cabinet_spacing, b.cabinet_spacing);
    EXPECT_EQ(a.prop_spacing, b.prop_spacing);
    EXPECT_EQ(a.niche_spacing, b.niche_spacing);
    EXPECT_EQ(a.crosscuts, b.crosscuts);
  }
  EXPECT_EQ(file.tunnel.width, code.tunnel.width);
  EXPECT_EQ(file.tunnel.height, code.tunnel.height);
  EXPECT_EQ(file.tunnel.start, code.tunnel.start);
  EXPECT_LT(file.lidar.extrinsic.q_I_X.angularDistance(code.lidar.extrinsic.q_I_X), 1e-12);
  EXPECT_EQ(file.lidar.extrinsic.p_I_X, code.lidar.extrinsic.p_I_X);
  EXPECT_EQ(file.wheel.extrinsic.p_I_X, code.wheel.extrinsic.p_I_X);
  EXPECT_EQ(file.uwb.extrinsic.p_I_X, code.uwb.extrinsic.p_I_X);
  EXPECT_EQ(file.uwb.sphere_center, code.uwb.sphere_center);
  EXPECT_EQ(file.uwb.sphere_radius, code.uwb.sphere_radius);
  EXPECT_EQ(file.motion.speed, code.motion.speed);
  EXPECT_EQ(file.motion.travel, code.motion.travel);
  ASSERT_EQ(file.uwb.anchors.size(), code.uwb.anchors.size());
  for (size_t i = 0; i < code.uwb.anchors.size(); ++i) {
    EXPECT_EQ(file.uwb.anchors[i].id, code.uwb.anchors[i].id);
    EXPECT_EQ(file.uwb.anchors[i].p_G, code.uwb.anchors[i].p_G);
  }
  EXPECT_LT((file.motion.p_G_I - Eigen::Vector3d(11.490, -0.019, 0.971)).norm(), 1e-12);
  ASSERT_EQ(file.uwb.anchors.size(), 4u);
  EXPECT_EQ(file.uwb.anchors[3].id, 103);
  EXPECT_LT((file.uwb.anchors[3].p_G - Eigen::Vector3d(11.510, -1.532, 0.115)).norm(), 1e-12);
  const Trajectory traj(file);
  EXPECT_GE(traj.duration(), 400.0);
  EXPECT_LE(traj.duration(), 540.0);
}

TEST(SimScenario, ErrorsNameKeyAndLine) {
  try {
    parse_scenario("seed: 3\nmotion:\n  speed: 0.3\n  sped: 2\n", "bad.yaml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("motion.sped"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_scenario("motion: {speed: -1}\n"), ScenarioError);
  EXPECT_THROW(parse_scenario("lidar: {layout: ouster}\n"), ScenarioError);
  EXPECT_THROW(parse_scenario("uwb: {anchors: [{id: 1}]}\n"), ScenarioError);
  EXPECT_THROW(parse_scenario("faults: {imu_gap: [{t_begin: 3, t_end: 2}]}\n"), ScenarioError);
  EXPECT_THROW(parse_scenario("tunnel: {segments: [{type: spiral}]}\n"), ScenarioError);
  EXPECT_THROW(parse_scenario("seed: [1\n"), ScenarioError);
  EXPECT_THROW(parse_scenario("control_points: 1\n"), ScenarioError);
  try {  // the roughness lattice needs cells of at least 1 mm (SurfaceRoughness): said by the reader, with the line
    parse_scenario("seed: 3\nlidar:\n  roughness: 0.02\n  roughness_scale: 0.0005\n", "rough.yaml");
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("rough.yaml:4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lidar.roughness_scale"), std::string::npos) << e.what();
  }
  EXPECT_DOUBLE_EQ(parse_scenario("lidar: {roughness_scale: 0.001}\n").lidar.roughness_scale, 0.001);
  EXPECT_EQ(parse_scenario("control_points: 40\n").control_points, 40);
  EXPECT_THROW(resolve_scenario("no_such_scenario"), ScenarioError);
}

TEST(SimScenario, UwbClustersParseAfterTheTopLevelOne) {
  const Scenario sc = parse_scenario(
      "uwb:\n"
      "  nlos_prob: 0.05\n"
      "  anchors: [{id: 1, position: [0, 1, 2]}, {id: 2, position: [4, 1, 2], bias: 0.03}]\n"
      "  sphere_center: [2, 0, 2]\n"
      "  sphere_radius: 8\n"
      "  clusters:\n"
      "    - {center: [50, 0, 2], radius: 10, nlos_prob: 0.15,\n"
      "       anchors: [{id: 7, position: [49, 1, 2], bias: -0.02}, {id: 8, position: [51, 1, 2]}]}\n"
      "    - {center: [90, 0, 2], anchors: [{id: 9, position: [90, 1, 2]}]}\n");
  ASSERT_EQ(sc.uwb.clusters.size(), 2u);
  EXPECT_EQ(sc.uwb.anchors[1].bias, std::optional<double>(0.03));
  EXPECT_FALSE(sc.uwb.anchors[0].bias);
  const std::vector<UwbCluster> clusters = uwb_clusters(sc.uwb);
  ASSERT_EQ(clusters.size(), 3u);
  EXPECT_EQ(clusters[0].center, Eigen::Vector3d(2, 0, 2));
  EXPECT_EQ(clusters[0].radius, 8.0);
  EXPECT_EQ(clusters[0].anchors.size(), 2u);
  EXPECT_EQ(clusters[0].nlos_prob, std::optional<double>(0.05));
  EXPECT_EQ(clusters[1].center, Eigen::Vector3d(50, 0, 2));
  EXPECT_EQ(clusters[1].radius, 10.0);
  EXPECT_EQ(clusters[1].nlos_prob, std::optional<double>(0.15));
  ASSERT_EQ(clusters[1].anchors.size(), 2u);
  EXPECT_EQ(clusters[1].anchors[0].id, 7);
  EXPECT_EQ(clusters[1].anchors[0].bias, std::optional<double>(-0.02));
  EXPECT_EQ(clusters[2].radius, 21.0);                            // the default r_max
  EXPECT_EQ(clusters[2].nlos_prob, std::optional<double>(0.05));  // uwb.nlos_prob
  // Without top-level anchors the clusters are all there is (the default anchors must be cleared for that).
  const Scenario only = parse_scenario(
      "uwb: {anchors: [], clusters: [{center: [5, 0, 2], anchors: [{id: 100, "
      "position: [5, 1, 2]}]}]}\n");
  ASSERT_EQ(uwb_clusters(only.uwb).size(), 1u);
  EXPECT_EQ(uwb_clusters(only.uwb)[0].center, Eigen::Vector3d(5, 0, 2));
  EXPECT_EQ(uwb_clusters(default_scenario().uwb).size(), 1u);
}

TEST(SimScenario, UwbClusterErrorsNameTheKey) {
  auto error_of = [](const std::string& yaml) {
    try {
      parse_scenario(yaml, "bad.yaml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto expect_error = [&](const std::string& yaml, const std::vector<std::string>& parts) {
    const std::string what = error_of(yaml);
    for (const std::string& p : parts) EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' in: " << what;
  };
  // 101 is a default anchor of the top-level cluster.
  expect_error(
      "uwb:\n  clusters:\n    - center: [50, 0, 2]\n      anchors:\n        - {id: 7, position: [1, 1, 1]}\n"
      "        - {id: 101, position: [2, 1, 1]}\n",
      {"bad.yaml:6", "uwb.clusters[0].anchors[1].id", "anchor id 101 is also uwb.anchors[1]'s"});
  expect_error(
      "uwb:\n  clusters:\n    - {center: [50, 0, 2], anchors: [{id: 7, position: [1, 1, 1]}]}\n"
      "    - {center: [90, 0, 2], anchors: [{id: 7, position: [1, 1, 1]}]}\n",
      {"bad.yaml:4", "uwb.clusters[1].anchors[0].id", "also uwb.clusters[0].anchors[0]'s"});
  expect_error("uwb: {clusters: [{center: [50, 0, 2], radius: 0, anchors: [{id: 7, position: [1, 1, 1]}]}]}\n",
               {"bad.yaml:1", "uwb.clusters[0].radius", "> 0"});
  expect_error("uwb: {clusters: [{center: [50, 0, 2], radius: -3, anchors: [{id: 7, position: [1, 1, 1]}]}]}\n",
               {"uwb.clusters[0].radius"});
  expect_error("uwb: {clusters: [{radius: 5, anchors: [{id: 7, position: [1, 1, 1]}]}]}\n",
               {"uwb.clusters[0].center", "missing"});
  expect_error("uwb:\n  clusters: [{center: [50, 0, 2]}]\n",
               {"bad.yaml:2", "uwb.clusters[0].anchors", "at least one anchor"});
  expect_error("uwb: {clusters: [{center: [50, 0, 2], anchors: [{id: 7, position: [1, 1, 1], zone: 2}]}]}\n",
               {"uwb.clusters[0].anchors[0].zone", "unknown"});
  expect_error("uwb: {anchors: [{id: 1, position: [0, 0, 0], bias: x}]}\n", {"uwb.anchors[0].bias"});
}

TEST(SimScenario, FaultsParse) {
  const Scenario sc = parse_scenario(
      "faults:\n  lidar_blackout: [{t_begin: 10, t_end: 15}]\n  uwb_dropout: [{t_begin: 1, t_end: 2, anchor: 101}]\n"
      "  wheel_stuck: [{t_begin: 5, t_end: 6}]\n");
  ASSERT_EQ(sc.faults.lidar_blackout.size(), 1u);
  EXPECT_TRUE(sc.faults.lidar_blackout[0].contains(12.0));
  EXPECT_EQ(sc.faults.uwb_dropout[0].anchor, 101);
  EXPECT_EQ(sc.faults.wheel_stuck.size(), 1u);
}

}  // namespace
}  // namespace liuw::sim
