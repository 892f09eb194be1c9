// The UWB model with several anchor clusters (zones): ranges only inside the sphere of the anchor's own cluster,
// the per-anchor bias, per-cluster NLOS, the ground truth of every range, and the config that states the zones.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "liuw/core/uwb_zones.hpp"
#include "liuw/io/config_yaml.hpp"
#include "liuw/sim/scenario.hpp"
#include "liuw/sim/simulator.hpp"
#include "liuw/sim/trajectory.hpp"
#include "liuw/sim/uwb_model.hpp"
#include "two_clusters.hpp"

namespace liuw::sim {
namespace {

Eigen::Vector3d tag_at(const Scenario& sc, const Trajectory& traj, double t) {
  const TrueState s = traj.state(t - sc.t0);
  return s.p_G_I + s.R_G_I * sc.uwb.extrinsic.p_I_X;
}

const Anchor* find_anchor(const UwbCluster& c, int id) {
  for (const Anchor& a : c.anchors) {
    if (a.id == id) return &a;
  }
  return nullptr;
}

TEST(SimUwb, RangesOnlyInsideTheirClustersSphereWithTheAnchorsBias) {
  Scenario sc = two_cluster_scenario();
  sc.noise_free = true;  // no noise, no global bias, no NLOS: range - true range = the anchor's own bias
  const Trajectory traj(sc);
  const UwbData d = simulate_uwb(sc, traj, traj.duration());
  const std::vector<UwbCluster> clusters = uwb_clusters(sc.uwb);
  ASSERT_EQ(clusters.size(), 2u);
  ASSERT_EQ(d.range_truth.size(), d.ranges.size());
  std::map<int, size_t> per_anchor;
  for (size_t i = 0; i < d.ranges.size(); ++i) {
    const UwbRange& r = d.ranges[i];
    const RangeTruth& g = d.range_truth[i];
    ASSERT_TRUE(g.zone == 1 || g.zone == 2) << g.zone;
    const UwbCluster& c = clusters[static_cast<size_t>(g.zone - 1)];
    const Anchor* a = find_anchor(c, r.anchor_id);
    ASSERT_NE(a, nullptr) << "anchor " << r.anchor_id << " is not in zone " << g.zone;
    const Eigen::Vector3d tag = tag_at(sc, traj, r.t);  // to 2.4e-7 s: the resolution of the absolute time
    EXPECT_LE((tag - c.center).norm(), c.radius + 1e-6) << "t=" << r.t - sc.t0;
    EXPECT_NEAR(g.true_range, (tag - a->p_G).norm(), 1e-6);
    EXPECT_NEAR(r.range - g.true_range, a->bias.value_or(0.0), 1e-9);
    EXPECT_FALSE(g.nlos);
    ++per_anchor[r.anchor_id];
  }
  EXPECT_EQ(per_anchor.size(), 7u);
  for (const auto& [id, n] : per_anchor) EXPECT_GE(n, 8u) << id;
  // A range in every 0.1 s slot while the tag is in a sphere, none outside.
  size_t covered = 0;
  for (double t = 0.0; t < traj.duration() - 1e-9; t += 0.1) {
    const Eigen::Vector3d tag = tag_at(sc, traj, sc.t0 + t);
    covered += (tag - clusters[0].center).norm() <= clusters[0].radius ||
               (tag - clusters[1].center).norm() <= clusters[1].radius;
  }
  EXPECT_EQ(d.ranges.size(), covered);
  // Positions come from the anchors of the cluster the tag is in: near the tag (the clusters are 20 m apart), off
  // by the anchor biases, ranges up to 0.4 s old at 1.5 m/s and the weak geometry at the spheres' edges.
  size_t in_zone[2] = {0, 0};
  std::vector<double> errors;
  for (const UwbPosition& p : d.positions) {
    const Eigen::Vector3d tag = tag_at(sc, traj, p.t);
    errors.push_back((p.p_G_U - tag).norm());
    EXPECT_LT(errors.back(), 3.0) << "t=" << p.t - sc.t0;
    ++in_zone[(tag - clusters[0].center).norm() <= clusters[0].radius ? 0 : 1];
  }
  EXPECT_GE(in_zone[0], 20u);
  EXPECT_GE(in_zone[1], 20u);
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.5);
}

TEST(SimUwb, NlosOutliersOnlyInTheClusterThatHasThemAndFlagged) {
  Scenario sc = two_cluster_scenario();
  sc.uwb.nlos_prob = 0.0;  // the first cluster's (no nlos_prob of its own); the second has 0.3
  const Trajectory traj(sc);
  const UwbData d = simulate_uwb(sc, traj, traj.duration());
  const std::vector<UwbCluster> clusters = uwb_clusters(sc.uwb);
  size_t n[2] = {0, 0}, nlos[2] = {0, 0};
  const double tol = 5.0 * sc.uwb.range_std;
  for (size_t i = 0; i < d.ranges.size(); ++i) {
    const RangeTruth& g = d.range_truth[i];
    const size_t z = static_cast<size_t>(g.zone - 1);
    const Anchor* a = find_anchor(clusters[z], d.ranges[i].anchor_id);
    ASSERT_NE(a, nullptr);
    const double excess = d.ranges[i].range - g.true_range - a->bias.value_or(sc.uwb.range_bias);
    if (g.nlos) {  // the outlier added: uniform in nlos_min .. nlos_max on top of the noise
      EXPECT_GT(excess, sc.uwb.nlos_min - tol);
      EXPECT_LT(excess, sc.uwb.nlos_max + tol);
    } else {
      EXPECT_LT(std::abs(excess), tol);
    }
    ++n[z];
    nlos[z] += g.nlos;
  }
  ASSERT_GE(n[1], 60u);
  EXPECT_EQ(nlos[0], 0u);
  const double share = static_cast<double>(nlos[1]) / static_cast<double>(n[1]);
  EXPECT_GT(share, 0.15);
  EXPECT_LT(share, 0.45);
}

TEST(SimUwb, WhereSpheresOverlapTheFirstClusterAnswers) {
  Scenario sc = two_cluster_scenario();
  sc.noise_free = true;
  sc.uwb.clusters[0].center = Eigen::Vector3d(20.0, 0.0, 2.0);
  sc.uwb.clusters[0].radius = 9.0;  // overlaps the first sphere for x in 11 .. 16 m
  const Trajectory traj(sc);
  const UwbData d = simulate_uwb(sc, traj, traj.duration());
  size_t overlap = 0, second = 0;
  for (size_t i = 0; i < d.ranges.size(); ++i) {
    const Eigen::Vector3d tag = tag_at(sc, traj, d.ranges[i].t);
    const bool in_first = (tag - sc.uwb.sphere_center).norm() <= sc.uwb.sphere_radius;
    EXPECT_EQ(d.range_truth[i].zone, in_first ? 1 : 2) << "t=" << d.ranges[i].t - sc.t0;
    overlap += in_first && (tag - sc.uwb.clusters[0].center).norm() <= sc.uwb.clusters[0].radius;
    second += !in_first;
  }
  EXPECT_GE(overlap, 20u);
  EXPECT_GE(second, 20u);
}

TEST(SimUwb, ConfigHasAZonePerClusterAndEveryAnchorsZoneAndBias) {
  const Scenario sc = two_cluster_scenario();
  const Config c = io::parse_config(io::to_yaml(make_config(sc)), "config.yaml");  // validates it too
  EXPECT_FALSE(c.uwb.sphere_center);
  EXPECT_FALSE(c.uwb.sphere_radius);
  ASSERT_EQ(c.uwb.zones.size(), 2u);
  EXPECT_EQ(c.uwb.zones[0].center, Eigen::Vector3d(10, 0, 2));
  EXPECT_EQ(c.uwb.zones[0].radius, 6.0);
  EXPECT_EQ(c.uwb.zones[1].center, Eigen::Vector3d(30, 0, 2));
  EXPECT_EQ(c.uwb.zones[1].radius, 6.0);
  EXPECT_NEAR(c.uwb.range_bias, sc.uwb.range_bias, 1e-12);
  const std::vector<int> ids = {100, 101, 102, 200, 201, 202, 203}, zones = {1, 1, 1, 2, 2, 2, 2};
  const std::map<int, double> biases = {{101, 0.07}, {200, 0.05}, {201, -0.03}};
  ASSERT_EQ(c.uwb.anchors.size(), ids.size());
  const std::vector<int> of = anchor_zones(c.uwb, uwb_zones(c.uwb));
  for (size_t i = 0; i < ids.size(); ++i) {
    const Anchor& a = c.uwb.anchors[i];
    EXPECT_EQ(a.id, ids[i]);
    EXPECT_EQ(a.zone, zones[i]) << a.id;
    EXPECT_EQ(of[i], zones[i] - 1) << a.id;
    const auto it = biases.find(a.id);
    EXPECT_EQ(a.bias, it == biases.end() ? std::nullopt : std::optional<double>(it->second)) << a.id;
    EXPECT_NEAR(anchor_bias(c.uwb, a), it == biases.end() ? sc.uwb.range_bias : it->second, 1e-12) << a.id;
  }
}

TEST(SimUwb, OneClusterIsTheShorthandWhicheverWayItIsGiven) {
  // The top-level form (every shipped scenario) and the same cluster given under clusters: the same ranges and
  // the same config.yaml, with the one-zone sphere_center / sphere_radius and no zones.
  Scenario top = load_scenario(resolve_scenario("test_short"));
  Scenario listed = top;
  listed.uwb.anchors.clear();
  listed.uwb.clusters = {{top.uwb.sphere_center, top.uwb.sphere_radius, top.uwb.anchors, std::nullopt}};
  const std::string text = io::to_yaml(make_config(top));
  EXPECT_EQ(io::to_yaml(make_config(listed)), text);
  EXPECT_NE(text.find("  zones: []\n  sphere_center: [13.963, 0.0, 2.249]\n  sphere_radius: 21.0\n"), std::string::npos)
      << text;
  EXPECT_EQ(text.find(", bias:"), std::string::npos);
  EXPECT_NE(text.find("- {id: 100, position: [11.376, 1.694, 2.249], zone: 0}"), std::string::npos);
  const Trajectory traj(top);
  const UwbData a = simulate_uwb(top, traj, 12.0), b = simulate_uwb(listed, traj, 12.0);
  ASSERT_EQ(a.ranges.size(), b.ranges.size());
  ASSERT_GE(a.ranges.size(), 100u);
  for (size_t i = 0; i < a.ranges.size(); ++i) {
    EXPECT_EQ(a.ranges[i].anchor_id, b.ranges[i].anchor_id);
    EXPECT_EQ(a.ranges[i].range, b.ranges[i].range);
  }
  EXPECT_EQ(a.positions.size(), b.positions.size());
}

}  // namespace
}  // namespace liuw::sim
