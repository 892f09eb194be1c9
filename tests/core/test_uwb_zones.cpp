// UWB zones (uwb_zones.hpp): the config's forms, which anchor belongs where, per-anchor range biases, the zones
// the updater hears, and the mode switch's LIU inside any zone or entered by a zone's ranges (mode_switch.hpp).
#include <gtest/gtest.h>

#include "liuw/core/mode_switch.hpp"
#include "liuw/core/uwb_model.hpp"
#include "liuw/core/uwb_updater.hpp"
#include "liuw/core/uwb_zones.hpp"

namespace liuw {
namespace {

Anchor anchor(int id, const Eigen::Vector3d& p, int zone = 0, std::optional<double> bias = std::nullopt) {
  return Anchor{id, p, zone, bias};
}

/// Two clusters 280 m apart along x, as a roadway has them.
UwbConfig two_zones() {
  UwbConfig u;
  u.zones = {UwbZone{Eigen::Vector3d(14, 0, 2), 21.0}, UwbZone{Eigen::Vector3d(280, 0, 2), 21.0}};
  u.anchors = {anchor(100, {11, 2, 2}), anchor(101, {17, -2, 2}), anchor(200, {277, 2, 2}), anchor(201, {283, -2, 0})};
  return u;
}

TEST(UwbZones, TheFormsOfTheConfig) {
  UwbConfig u = two_zones();
  ASSERT_EQ(uwb_zones(u).size(), 2u);
  EXPECT_EQ(uwb_zones(u)[1].center, Eigen::Vector3d(280, 0, 2));
  // The one-zone shorthand, radius absent: the paper's 21 m.
  u.zones.clear();
  u.sphere_center = Eigen::Vector3d(1, 2, 3);
  ASSERT_EQ(uwb_zones(u).size(), 1u);
  EXPECT_EQ(uwb_zones(u)[0].center, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(uwb_zones(u)[0].radius, kDefaultZoneRadius);
  u.sphere_radius = 30.0;
  EXPECT_EQ(uwb_zones(u)[0].radius, 30.0);
  // Neither: around the anchors' centroid.
  u.sphere_center.reset();
  u.sphere_radius.reset();
  u.anchors = {anchor(1, {0, 0, 0}), anchor(2, {4, 0, 0}), anchor(3, {4, 4, 0}), anchor(4, {0, 4, 2})};
  EXPECT_TRUE(uwb_zones(u)[0].center.isApprox(Eigen::Vector3d(2, 2, 0.5)));
  u.anchors.clear();
  EXPECT_EQ(uwb_zones(u)[0].center, Eigen::Vector3d::Zero());
}

TEST(UwbZones, AnAnchorBelongsToItsSphereOrToTheZoneItNames) {
  UwbConfig u = two_zones();
  u.anchors.push_back(anchor(300, {150, 0, 2}));           // in no sphere
  u.anchors.push_back(anchor(301, {150, 0, 2}, 2));        // named: zone 2
  u.anchors.push_back(anchor(302, {12, 0, 2}, 3));         // in zone 1's sphere, but names zone 3
  u.zones.push_back(UwbZone{Eigen::Vector3d(30, 0, 2), 21.0});  // overlaps zone 1: 12 m from it, 18 m from this
  u.anchors[3].zone = 0;
  std::vector<int> of = anchor_zones(u, uwb_zones(u));
  EXPECT_EQ(of, (std::vector<int>{0, 0, 1, 1, -1, 1, 2}));
  u.anchors[6].zone = 4;  // names a zone that does not exist
  EXPECT_EQ(anchor_zones(u, uwb_zones(u))[6], -1);
  u.anchors[1].p_G = Eigen::Vector3d(25, 0, 2);  // in both spheres, nearer the third zone's centre
  EXPECT_EQ(anchor_zones(u, uwb_zones(u))[1], 2);
  // One zone: every anchor is its own, wherever it is.
  UwbConfig one;
  one.sphere_center = Eigen::Vector3d::Zero();
  one.anchors = {anchor(1, {500, 0, 0})};
  EXPECT_EQ(anchor_zones(one, uwb_zones(one)), std::vector<int>{0});
  EXPECT_EQ(anchor_bias(one, one.anchors[0]), one.range_bias);
  one.anchors[0].bias = 0.07;
  EXPECT_EQ(anchor_bias(one, one.anchors[0]), 0.07);
}

TEST(UwbZones, TheRangeModelSubtractsTheAnchorsOwnBias) {
  State x;
  x.p_G_I = Eigen::Vector3d(12, 0, 1);
  StateMat P = StateMat::Identity() * 1e-4;
  UwbConfig cfg;
  cfg.range_bias = 0.02;
  const Eigen::Vector3d a(16.678, 1.769, 2.247);
  const double d = (x.R_G_I * x.p_I_U + x.p_G_I - a).norm();
  // 0.3 m long: consistent with an anchor biased by 0.3 m, an outlier for one at the global 0.02 m.
  UwbRangeModel model(cfg, false, {{a, d + 0.3, RelativePose{}, 0.3}, {a, d + 0.3, RelativePose{}, std::nullopt}});
  NormalEquations ne;
  LinearizeContext ctx;
  ctx.P_prior = &P;
  ctx.x_prior = &x;
  const RowCounts c = model.linearize(x, ctx, ne);
  EXPECT_EQ(c.used, 1);
  EXPECT_EQ(c.rejected, 1);
  EXPECT_NEAR(ne.cost, 0.0, 1e-18);  // the used row's residual is exactly zero
}

TEST(UwbZones, TheUpdaterHearsTheZonesOfTheAnchorsThatRanged) {
  UwbConfig u = two_zones();
  u.anchors[2].bias = 0.25;
  UwbUpdater upd(u, false);
  ImuTrajectory traj;
  TrajectorySample s;
  s.t = 0.9;
  traj.push(s);
  s.t = 1.0;
  traj.push(s);
  std::vector<MeasurementModel*> models;
  EXPECT_TRUE(upd.add(UwbRange{0.95, 200, 5.0}, 0.0));
  EXPECT_TRUE(upd.add(UwbRange{0.96, 999, 5.0}, 0.0));  // an unknown anchor: heard nowhere
  EXPECT_EQ(upd.collect(0.9, 1.0, traj, Mode::kLIO, models), 0u);  // no models outside LIU ...
  EXPECT_TRUE(models.empty());
  EXPECT_EQ(upd.heard(), std::vector<int>{1});  // ... but zone 2 is heard
  EXPECT_TRUE(upd.add(UwbPosition{1.0, Eigen::Vector3d(15, 0, 1)}, 0.0));  // a tag position inside zone 1
  upd.collect(0.9, 1.0, traj, Mode::kLIU, models);
  EXPECT_EQ(upd.heard(), (std::vector<int>{1, 0}));
  ASSERT_EQ(models.size(), 1u);  // the known anchor's range (positions are not asked for by default)
  // Its bias is the anchor's: a state at 5.25 m from anchor 200 sees a zero residual.
  State x;
  x.p_G_I = u.anchors[2].p_G + Eigen::Vector3d(4.75, 0, 0) - x.R_G_I * x.p_I_U;
  StateMat P = StateMat::Identity() * 1e-4;
  NormalEquations ne;
  LinearizeContext ctx;
  ctx.P_prior = &P;
  EXPECT_EQ(models[0]->linearize(x, ctx, ne).used, 1);
  EXPECT_NEAR(ne.cost, 0.0, 1e-12);
}

DegeneracyResult clear() {
  DegeneracyResult d;
  d.sigma_p = Eigen::Vector3d(1e-4, 1e-4, 1e-4);
  d.sigma_r = Eigen::Vector3d(1e-5, 1e-5, 1e-5);
  return d;
}

TEST(ModeSwitch, LiuInsideAnyZone) {
  ModeSwitch ms(two_zones(), WheelConfig{}, DegeneracyConfig{}, ModeConfig{});  // margin 0.5, min_scans 3
  double t = 0.0;
  auto at = [&](double x) { return ms.update(Eigen::Vector3d(x, 0, 2), clear(), t += 0.1); };
  EXPECT_EQ(at(14), Mode::kLIU);
  EXPECT_EQ(ms.zone(), 1);
  for (int i = 0; i < 3; ++i) at(100);
  EXPECT_EQ(ms.mode(), Mode::kLIO);
  EXPECT_EQ(ms.zone(), 0);
  EXPECT_EQ(at(280 - 20.8), Mode::kLIO);  // inside r_max, not past the margin
  for (int i = 0; i < 3; ++i) at(270);
  EXPECT_EQ(ms.mode(), Mode::kLIU);
  EXPECT_EQ(ms.zone(), 2);
}

TEST(ModeSwitch, AZoneIsEnteredByItsRangesAfterSilence) {
  ModeConfig modes;
  modes.zone_silence = 2.0;
  ModeSwitch ms(two_zones(), WheelConfig{}, DegeneracyConfig{}, modes);
  double t = 0.0;
  auto step = [&](double x, bool heard_zone2) {
    t += 0.1;
    if (heard_zone2) ms.hear(1, t);
    return ms.update(Eigen::Vector3d(x, 0, 2), clear(), t);
  };
  EXPECT_EQ(step(150, false), Mode::kLIO);
  // The estimate lags 5 m behind: outside zone 2's sphere while its ranges arrive. LIU at once, in zone 2.
  EXPECT_EQ(step(254, true), Mode::kLIU);
  EXPECT_EQ(ms.zone(), 2);
  EXPECT_TRUE(ms.entered_by_ranges(1));
  for (int i = 0; i < 10; ++i) EXPECT_EQ(step(254, i % 3 == 0), Mode::kLIU);  // gaps shorter than the silence
  // The estimate reaches the sphere: the sphere holds LIU from now on.
  for (int i = 0; i < 3; ++i) step(265, true);
  EXPECT_FALSE(ms.entered_by_ranges(1));
  EXPECT_EQ(ms.mode(), Mode::kLIU);
  // Leaving the sphere while the last ranges still come (the truth is a little behind): LIO after min_scans;
  // ranges that never fell silent do not bring LIU back.
  for (int i = 0; i < 3; ++i) step(302, true);
  EXPECT_EQ(ms.mode(), Mode::kLIO);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(step(303, true), Mode::kLIO);
  // Entered by ranges and then silent for longer than zone_silence: LIO again.
  for (int i = 0; i < 30; ++i) step(310, false);
  EXPECT_EQ(step(240, true), Mode::kLIU);
  for (int i = 0; i < 19; ++i) step(240, false);
  EXPECT_EQ(ms.mode(), Mode::kLIU);  // 1.9 s of silence: not yet zone_silence
  step(240, false);
  EXPECT_EQ(step(240, false), Mode::kLIO);
  EXPECT_EQ(ms.zone(), 0);
}

TEST(ModeSwitch, UwbOffNeverEntersAZone) {
  UwbConfig u = two_zones();
  u.enabled = false;
  ModeSwitch ms(u, WheelConfig{}, DegeneracyConfig{}, ModeConfig{});
  ms.hear(1, 1.0);
  EXPECT_EQ(ms.update(Eigen::Vector3d(14, 0, 2), clear(), 1.0), Mode::kLIO);
}

}  // namespace
}  // namespace liuw
