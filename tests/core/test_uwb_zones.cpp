// UWB zones (uwb_zones.hpp): the config's forms, which anchor belongs where, per-anchor range biases, the zones
// the updater hears, and the mode switch's LIU inside any zone or entered by a zone's ranges (mode_switch.hpp).
#include <gtest/gtest.h>

#include <map>

#include "liuw/core/mode_switch.hpp"
#include <random>

#include "liuw/core/uwb_heading.hpp"
#include "liuw/core/uwb_model.hpp"
#include "liuw/core/uwb_reentry.hpp"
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
  EXPECT_EQ(upd.collect(0.9, 1.0, traj, State{}, StateMat::Identity(), Mode::kLIO, models), 0u);  // no models outside LIU ...
  EXPECT_TRUE(models.empty());
  EXPECT_EQ(upd.heard(), std::vector<int>{1});  // ... but zone 2 is heard
  EXPECT_TRUE(upd.add(UwbPosition{1.0, Eigen::Vector3d(15, 0, 1)}, 0.0));  // a tag position inside zone 1
  upd.collect(0.9, 1.0, traj, State{}, StateMat::Identity(), Mode::kLIU, models);
  EXPECT_EQ(upd.heard(), (std::vector<int>{1, 0}));
  ASSERT_EQ(models.size(), 1u);  // the known anchor's range (positions are not asked for by default)
  // Its bias is the anchor's: a state 4.75 m from anchor 200 (5.0 measured, 0.25 of it bias) sees a zero residual.
  State x;
  x.p_G_I = u.anchors[2].p_G + Eigen::Vector3d(4.75, 0, 0) - x.R_G_I * x.p_I_U;
  StateMat P = StateMat::Identity() * 1e-4;
  NormalEquations ne;
  LinearizeContext ctx;
  ctx.P_prior = &P;
  EXPECT_EQ(models[0]->linearize(x, ctx, ne).used, 1);
  EXPECT_NEAR(ne.cost, 0.0, 1e-12);
}

/// A second of ranges at 10 Hz, round robin over zone 2's anchors, from a tag driving along x at 0.3 m/s that
/// is predicted `err` off; ranges listed in `nlos` get that much extra (NLOS).
std::vector<ReentryRange> ranges_of_a_second(const Eigen::Vector3d& err, const std::map<int, double>& nlos,
                                             std::mt19937& rng) {
  const UwbConfig u = two_zones();
  const std::vector<Eigen::Vector3d> anchors = {{277, 2, 2.2}, {283, 2, 2.2}, {283, -2, 2.2}, {277, -2, 0.1}};
  std::normal_distribution<double> n(0.0, 0.04);
  std::vector<ReentryRange> rs;
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector3d truth(262.0 + 0.03 * i, 0.2, 1.3);
    ReentryRange r;
    r.anchor_id = 200 + i % 4;
    r.p_G_anchor = anchors[static_cast<size_t>(i % 4)];
    r.q_G = truth - err;
    r.range = (truth - r.p_G_anchor).norm() + n(rng) + (nlos.count(i) ? nlos.at(i) : 0.0);
    rs.push_back(r);
  }
  return rs;
}

TEST(UwbReentry, TheJointCheckFindsTheDriftAndTheNlosRanges) {
  std::mt19937 rng(5);
  // A filter that believes 2 cm (as after a long LIW drive), widened by the default reentry_prior_std.
  const Eigen::Matrix3d P_p = (0.02 * 0.02 + 0.5 * 0.5) * Eigen::Matrix3d::Identity();
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE(trial);
    const Eigen::Vector3d err(-3.0 + 0.3 * trial, 0.15, -0.05);  // metres behind or ahead along the roadway
    const std::map<int, double> nlos = {{3, 0.4}, {6, 1.5}};
    const std::vector<ReentryRange> rs = ranges_of_a_second(err, nlos, rng);
    const ReentryResult c = check_reentry(rs, P_p, ReentryCriteria{});
    ASSERT_TRUE(c.ok);
    EXPECT_LT(std::abs(c.offset.x() - err.x()), 0.10);
    EXPECT_LT((c.offset - err).norm(), 0.8);  // lateral and vertical are weak from 15 m away (the filter, which fuses
                                              // the ranges themselves, knows them better)
    EXPECT_FALSE(c.inlier[3]);
    EXPECT_FALSE(c.inlier[6]);
    EXPECT_GE(c.inliers, 7);  // of the 8 clean ones
    EXPECT_EQ(c.anchors, 4);
  }
  // Ranges from two anchors only cannot be checked.
  std::vector<ReentryRange> two = ranges_of_a_second(Eigen::Vector3d(2, 0, 0), {}, rng);
  for (ReentryRange& r : two) r.anchor_id = 200 + r.anchor_id % 2;
  EXPECT_FALSE(check_reentry(two, P_p, ReentryCriteria{}).ok);
  // Nor one whose consistent set is too small a share: 13 clean ranges and 7 that agree among themselves on another
  // offset (1 m further, as a burst of long ranges can) are 65 % < min_share 75 %; with min_share 0.6 it passes.
  {
    std::vector<ReentryRange> mixed = ranges_of_a_second(Eigen::Vector3d(2, 0, 0), {}, rng);
    const std::vector<ReentryRange> more = ranges_of_a_second(Eigen::Vector3d(2, 0, 0), {}, rng);
    mixed.insert(mixed.end(), more.begin(), more.end());
    ASSERT_EQ(mixed.size(), 20u);
    for (size_t i = 0; i < 7; ++i) {
      ReentryRange& r = mixed[1 + 2 * i];
      r.range = (r.q_G + Eigen::Vector3d(3, 0, 0) - r.p_G_anchor).norm();
    }
    EXPECT_FALSE(check_reentry(mixed, P_p, ReentryCriteria{}).ok);
    ReentryCriteria lenient;
    lenient.min_share = 0.6;
    EXPECT_TRUE(check_reentry(mixed, P_p, lenient).ok);
  }
  // Nor a second where most ranges disagree (every other range NLOS).
  std::map<int, double> half;
  for (int i = 0; i < 10; i += 2) half[i] = 0.5 + 0.2 * i;
  EXPECT_FALSE(check_reentry(ranges_of_a_second(Eigen::Vector3d(2, 0, 0), half, rng), P_p, ReentryCriteria{}).ok);
}

TEST(UwbReentry, TheUpdaterHoldsTheFirstSecondAndFusesOnlyTheConsistentRanges) {
  UwbConfig u = two_zones();
  u.anchors = {anchor(200, {277, 2, 2.2}), anchor(201, {283, 2, 2.2}), anchor(202, {283, -2, 2.2}),
               anchor(203, {277, -2, 0.1})};
  u.range_bias = 0.0;
  UwbUpdater upd(u, false);
  State x;  // predicted 3 m behind the truth, standing still
  x.p_I_U.setZero();
  const Eigen::Vector3d truth(265, 0.1, 1.3);
  x.p_G_I = truth - Eigen::Vector3d(3, 0, 0);
  ImuTrajectory traj;
  TrajectorySample s;
  s.p_G_I = x.p_G_I;
  for (int k = 0; k <= 20; ++k) {
    s.t = 0.1 * k;
    traj.push(s);
  }
  const StateMat P_prior = StateMat::Identity() * 1e-4;  // 1 cm: the 3 m drift is 300 sigma
  upd.begin_reentry(0.0);
  int models_seen = 0;
  for (int k = 1; k <= 10; ++k) {
    const double t = 0.1 * k;
    const Eigen::Vector3d& a = u.anchors[static_cast<size_t>(k % 4)].p_G;
    const double nlos = (k == 5) ? 0.8 : 0.0;
    ASSERT_TRUE(upd.add(UwbRange{t - 0.05, 200 + k % 4, (truth - a).norm() + nlos}, t - 0.1));
    std::vector<MeasurementModel*> models;
    upd.collect(t - 0.1, t, traj, x, P_prior, Mode::kLIU, models);
    upd.prune_through(t);
    if (k < 10) {
      EXPECT_TRUE(models.empty()) << "held at " << t;
      EXPECT_FALSE(upd.reentry().done);
      continue;
    }
    ASSERT_EQ(models.size(), 1u);
    ++models_seen;
    EXPECT_TRUE(upd.reentry().done);
    EXPECT_TRUE(upd.reentry().ok);
    EXPECT_EQ(upd.reentry().held, 10);
    EXPECT_EQ(upd.reentry().used, 9);
    EXPECT_EQ(upd.reentry().rejected, 1);
    EXPECT_NEAR(upd.reentry().offset.x(), 3.0, 0.01);
    // Ungated although the prior is 3 m off with a tight covariance: all nine enter.
    StateMat P = StateMat::Identity() * 1e-4;
    NormalEquations ne;
    LinearizeContext ctx;
    ctx.P_prior = &P;
    EXPECT_EQ(models[0]->linearize(x, ctx, ne).used, 9);
  }
  EXPECT_EQ(models_seen, 1);
  // Afterwards the normal path: gated ranges.
  ASSERT_TRUE(upd.add(UwbRange{1.05, 200, 10.0}, 1.0));
  std::vector<MeasurementModel*> models;
  upd.collect(1.0, 1.1, traj, x, P_prior, Mode::kLIU, models);
  EXPECT_FALSE(upd.reentry().done);
  EXPECT_EQ(models.size(), 1u);
}

TEST(UwbHeading, TheFirstMetresOfRangesGiveTheHeadingOfTheTrack) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 0.04);
  const std::vector<Eigen::Vector3d> anchors = {{11.4, 1.7, 2.2}, {16.7, 1.8, 2.2}, {16.6, -1.5, 2.2}, {11.5, -1.5, 0.1}};
  const Eigen::Vector3d p0(11.5, 0.0, 1.4);
  for (const double deg : {-150.0, -40.0, 5.0, 40.0, 120.0}) {
    SCOPED_TRACE(deg);
    const double psi = deg * M_PI / 180.0;
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d t(0.10, -0.05, 0.02);
    std::vector<ReentryRange> rs;
    for (int i = 0; i < 200; ++i) {  // 20 s at 0.3 m/s along the roadway (x), 10 Hz round robin
      const Eigen::Vector3d truth = p0 + Eigen::Vector3d(0.03 * i, 0.0, 0.0);
      ReentryRange r;
      r.anchor_id = i % 4;
      r.p_G_anchor = anchors[static_cast<size_t>(i % 4)];
      r.q_G = p0 + Rz.transpose() * (truth - p0 - t);  // the track, turned by -psi and shifted
      r.range = (truth - r.p_G_anchor).norm() + n(rng) + (i % 37 == 5 ? 0.8 : 0.0);  // a few NLOS
      rs.push_back(r);
    }
    const HeadingResult h = solve_heading(rs, p0, ReentryCriteria{});
    ASSERT_TRUE(h.ok);
    EXPECT_LT(std::abs(std::remainder(h.psi - psi, 2.0 * M_PI)), 1.0 * M_PI / 180.0);
    EXPECT_LT(h.psi_std, 0.5 * M_PI / 180.0);
    EXPECT_LT((h.t - t).norm(), 0.15);
    EXPECT_GE(h.inliers, 185);  // of the 194 clean ones
  }
  // Standing still the ranges cannot tell the heading: the fit is not trusted.
  std::vector<ReentryRange> still;
  for (int i = 0; i < 100; ++i) {
    ReentryRange r;
    r.anchor_id = i % 4;
    r.p_G_anchor = anchors[static_cast<size_t>(i % 4)];
    r.q_G = p0;
    r.range = (p0 - r.p_G_anchor).norm() + n(rng);
    still.push_back(r);
  }
  EXPECT_FALSE(solve_heading(still, p0, ReentryCriteria{}).ok);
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
  auto at = [&](double x, int heard = -1) {
    t += 0.1;
    if (heard >= 0) ms.hear(heard, t);
    return ms.update(Eigen::Vector3d(x, 0, 2), clear(), t);
  };
  EXPECT_EQ(at(14), Mode::kLIU);  // the start, before the first range
  EXPECT_EQ(ms.zone(), 1);
  EXPECT_EQ(at(14, 0), Mode::kLIU);
  for (int i = 0; i < 3; ++i) at(100);
  EXPECT_EQ(ms.mode(), Mode::kLIO);
  EXPECT_EQ(ms.zone(), 0);
  EXPECT_EQ(at(280 - 20.8), Mode::kLIO);  // inside r_max, not past the margin
  for (int i = 0; i < 3; ++i) at(270, 1);
  EXPECT_EQ(ms.mode(), Mode::kLIU);
  EXPECT_EQ(ms.zone(), 2);
}

TEST(ModeSwitch, ASilentZoneIsNotLiu) {
  DegeneracyResult degenerate = clear();
  degenerate.sigma_p(0) = 0.08;
  degenerate.degenerate_p = degenerate.degenerate = true;
  ModeSwitch ms(two_zones(), WheelConfig{}, DegeneracyConfig{}, ModeConfig{});
  double t = 0.0;
  auto at = [&](double x, int heard = -1) {
    t += 0.1;
    if (heard >= 0) ms.hear(heard, t);
    return ms.update(Eigen::Vector3d(x, 0, 2), degenerate, t);
  };
  for (int i = 0; i < 5; ++i) EXPECT_EQ(at(14, 0), Mode::kLIU);
  // The UWB stops inside zone 1: LIU for zone_silence (2 s), then LIW (degenerate, the wheel).
  for (int i = 0; i < 19; ++i) EXPECT_EQ(at(14), Mode::kLIU);
  for (int i = 0; i < 3; ++i) at(14);
  EXPECT_EQ(ms.mode(), Mode::kLIW);
  EXPECT_EQ(ms.zone(), 0);
  EXPECT_EQ(at(14, 0), Mode::kLIU);  // it answers again
  // The estimate ran ahead into zone 2's sphere, never heard: LIW until its ranges arrive.
  for (int i = 0; i < 3; ++i) at(270);  // leaving zone 1 takes min_scans
  for (int i = 0; i < 5; ++i) EXPECT_EQ(at(270), Mode::kLIW);
  EXPECT_EQ(at(270, 1), Mode::kLIU);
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
