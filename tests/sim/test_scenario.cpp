// Scenario files: every shipped scenario loads and builds; errors name the file, key and line.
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
  EXPECT_EQ(file.tunnel.segments.size(), code.tunnel.segments.size());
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
  EXPECT_THROW(resolve_scenario("no_such_scenario"), ScenarioError);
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
