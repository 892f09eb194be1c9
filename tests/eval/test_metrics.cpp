// Metrics against closed forms: constant offsets, known rotations, a known scale, known per-step RPE errors,
// interpolation at control points, association with time offsets.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "liuw/eval/alignment.hpp"
#include "liuw/eval/association.hpp"
#include "liuw/eval/error_stats.hpp"
#include "liuw/eval/eval_error.hpp"
#include "liuw/eval/metrics.hpp"

namespace liuw::eval {
namespace {

Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

/// A curved, non-planar ground truth: stamps 0, dt, 2 dt, ...; yaw grows with the index.
Trajectory make_gt(std::size_t n, double dt = 0.1) {
  Trajectory gt;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i);
    Pose p;
    p.p_G_I = Eigen::Vector3d(2.0 * s, 5.0 * std::sin(0.3 * s), 0.5 * std::cos(0.2 * s));
    p.R_G_I = Rz(0.05 * s);
    gt.stamps.push_back(s * dt);
    gt.poses.push_back(p);
  }
  return gt;
}

/// est = S(gt): every pose mapped by p -> c R p + t, R_G_I -> R R_G_I.
Trajectory transformed(const Trajectory& gt, const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double c) {
  Trajectory est = gt;
  apply(Similarity{R, t, c}, est);
  return est;
}

TEST(ErrorStats, MatchesNumpyConventions) {
  const ErrorStats even = compute_stats({4.0, 1.0, 3.0, 2.0});
  EXPECT_DOUBLE_EQ(even.median, 2.5);
  EXPECT_DOUBLE_EQ(even.mean, 2.5);
  EXPECT_DOUBLE_EQ(even.std, std::sqrt(1.25));  // population std
  EXPECT_DOUBLE_EQ(even.rmse, std::sqrt(30.0 / 4.0));
  EXPECT_DOUBLE_EQ(even.sse, 30.0);
  EXPECT_DOUBLE_EQ(even.min, 1.0);
  EXPECT_DOUBLE_EQ(even.max, 4.0);
  EXPECT_DOUBLE_EQ(compute_stats({5.0, 1.0, 3.0}).median, 3.0);
  EXPECT_THROW(compute_stats({}), EvalError);
}

TEST(Ape, ConstantOffsetGivesItsNormEverywhere) {
  const Trajectory gt = make_gt(50);
  const Trajectory est = transformed(gt, Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3, -0.4, 1.2), 1.0);
  const ErrorStats s = compute_stats(ape_translation(gt, est));
  EXPECT_NEAR(s.rmse, 1.3, 1e-12);
  EXPECT_NEAR(s.min, 1.3, 1e-12);
  EXPECT_NEAR(s.max, 1.3, 1e-12);
  EXPECT_NEAR(s.std, 0.0, 1e-12);
  // A constant offset in G keeps every relative pose: RPE is zero.
  EXPECT_NEAR(compute_stats(rpe_translation(gt, est, 1, DeltaUnit::kFrames)).max, 0.0, 1e-12);
}

TEST(Ape, KnownRotationAboutTheOrigin) {
  const double theta = 0.2;
  const Trajectory gt = make_gt(40);
  const Trajectory est = transformed(gt, Rz(theta), Eigen::Vector3d::Zero(), 1.0);
  const std::vector<double> errors = ape_translation(gt, est);
  for (std::size_t i = 0; i < gt.size(); ++i) {
    // |R p - p| = 2 |p_xy| sin(theta / 2) for a rotation about z.
    const double expected = 2.0 * gt.poses[i].p_G_I.head<2>().norm() * std::sin(theta / 2.0);
    EXPECT_NEAR(errors[i], expected, 1e-12) << "pose " << i;
  }
}

TEST(Alignment, Se3RecoversAKnownRigidMotion) {
  const Trajectory gt = make_gt(30);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(4.0, -2.0, 0.5);
  Trajectory est = transformed(gt, R, t, 1.0);
  const Similarity S = align(gt, est, AlignMode::kSe3);
  EXPECT_NEAR((S.R - R.transpose()).norm(), 0.0, 1e-9);
  EXPECT_NEAR((S.t + R.transpose() * t).norm(), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(S.scale, 1.0);
  EXPECT_NEAR(compute_stats(ape_translation(gt, est)).max, 0.0, 1e-9);
  EXPECT_NEAR((est.poses[7].R_G_I - gt.poses[7].R_G_I).norm(), 0.0, 1e-9);
}

TEST(Alignment, Sim3RecoversAKnownScaleAndSe3Cannot) {
  const Trajectory gt = make_gt(30);
  const double c = 2.5;
  const Trajectory est = transformed(gt, Rz(0.4), Eigen::Vector3d(1, 2, 3), c);
  Trajectory sim3 = est;
  const Similarity S = align(gt, sim3, AlignMode::kSim3);
  EXPECT_NEAR(S.scale, 1.0 / c, 1e-12);
  EXPECT_NEAR(compute_stats(ape_translation(gt, sim3)).max, 0.0, 1e-9);
  Trajectory se3 = est;
  align(gt, se3, AlignMode::kSe3);
  EXPECT_GT(compute_stats(ape_translation(gt, se3)).rmse, 1.0);
}

TEST(Alignment, ReflectionIsNotAllowed) {
  // A mirrored planar+height point set: the best rotation must stay proper (det = +1).
  Eigen::Matrix3Xd x(3, 4), y(3, 4);
  x << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  y = x;
  y.row(2) *= -1.0;
  const Similarity S = umeyama(x, y, false);
  EXPECT_NEAR(S.R.determinant(), 1.0, 1e-12);
}

TEST(Alignment, DegeneratePointsAreAnError) {
  const Eigen::Matrix3Xd same = Eigen::Matrix3Xd::Ones(3, 5);
  EXPECT_THROW(umeyama(same, same, false), EvalError);
}

/// gt: 1 m steps along x, est: 1.1 m steps; identity orientation.
std::pair<Trajectory, Trajectory> stretched_line(std::size_t n) {
  Trajectory gt, est;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i);
    Pose g, e;
    g.p_G_I = Eigen::Vector3d(s, 0.0, 0.0);
    e.p_G_I = Eigen::Vector3d(1.1 * s, 0.0, 0.0);
    gt.poses.push_back(g);
    est.poses.push_back(e);
    gt.stamps.push_back(s);
    est.stamps.push_back(s);
  }
  return {gt, est};
}

TEST(Rpe, KnownPerStepErrorInFrames) {
  const auto [gt, est] = stretched_line(11);
  const ErrorStats one = compute_stats(rpe_translation(gt, est, 1, DeltaUnit::kFrames));
  EXPECT_EQ(one.n, 10u);
  EXPECT_NEAR(one.min, 0.1, 1e-12);
  EXPECT_NEAR(one.max, 0.1, 1e-12);
  const ErrorStats three = compute_stats(rpe_translation(gt, est, 3, DeltaUnit::kFrames));
  EXPECT_EQ(three.n, 3u);  // ids 0, 3, 6, 9
  EXPECT_NEAR(three.rmse, 0.3, 1e-12);
}

TEST(Rpe, DeltaInMetresFollowsTheEstimatesPath) {
  const auto [gt, est] = stretched_line(11);
  // Path on the estimate grows 1.1 m a step: >= 2 m first at index 2, then every 2 steps: ids 2,4,6,8,10.
  const auto pairs = rpe_pairs(est, 2.0, DeltaUnit::kMeters);
  ASSERT_EQ(pairs.size(), 4u);
  EXPECT_EQ(pairs.front(), std::make_pair(std::size_t{2}, std::size_t{4}));
  EXPECT_EQ(pairs.back(), std::make_pair(std::size_t{8}, std::size_t{10}));
  const ErrorStats s = compute_stats(rpe_translation(gt, est, 2.0, DeltaUnit::kMeters));
  EXPECT_NEAR(s.mean, 0.2, 1e-12);
  EXPECT_THROW(rpe_pairs(est, 100.0, DeltaUnit::kMeters), EvalError);
  EXPECT_THROW(rpe_pairs(est, 0.5, DeltaUnit::kFrames), EvalError);
}

TEST(Rpe, BodyFrameOffsetOnARotatingTrajectory) {
  // P_i = Q_i (I, d): E = (I, d - R_rel^T d), so |E_t| = 2 |d_xy| sin(alpha / 2) for yaw steps alpha.
  const Trajectory gt = make_gt(20);
  Trajectory est = gt;
  const Eigen::Vector3d d(0.5, -0.2, 0.3);
  for (Pose& p : est.poses) p.p_G_I += p.R_G_I * d;
  const double alpha = 0.05;
  const ErrorStats s = compute_stats(rpe_translation(gt, est, 1, DeltaUnit::kFrames));
  EXPECT_NEAR(s.min, 2.0 * d.head<2>().norm() * std::sin(alpha / 2.0), 1e-12);
  EXPECT_NEAR(s.max, 2.0 * d.head<2>().norm() * std::sin(alpha / 2.0), 1e-12);
}

TEST(ControlPoints, LinearInterpolationBetweenBracketingPoses) {
  Trajectory est;
  for (int i = 0; i <= 4; ++i) {
    Pose p;
    p.p_G_I = Eigen::Vector3d(i, 2.0 * i, i * i);  // z is not linear in t: tests the bracketing pair only
    est.poses.push_back(p);
    est.stamps.push_back(i);
  }
  EXPECT_NEAR((interpolate_position(est, 2.25) - Eigen::Vector3d(2.25, 4.5, 4.0 + 0.25 * 5.0)).norm(), 0, 1e-12);
  EXPECT_NEAR((interpolate_position(est, 4.0) - Eigen::Vector3d(4, 8, 16)).norm(), 0, 1e-12);
  const std::vector<ControlPoint> points{{1.5, Eigen::Vector3d(1.5, 3.0, 2.5 + 3.0), 2},
                                         {3.0, Eigen::Vector3d(3.0 + 0.6, 6.0 - 0.8, 9.0), 3}};
  const ControlPointErrors e = control_point_errors(est, points, "cp.csv");
  EXPECT_NEAR(e.errors[0], 3.0, 1e-12);
  EXPECT_NEAR(e.errors[1], 1.0, 1e-12);
  EXPECT_NEAR(e.total_err, 4.0, 1e-12);
  EXPECT_NEAR(e.avg_err, 2.0, 1e-12);
}

TEST(ControlPoints, PointOutsideTheSpanIsAnErrorNamingIt) {
  Trajectory est;
  for (int i = 0; i < 3; ++i) {
    est.poses.emplace_back();
    est.stamps.push_back(10.0 + i);
  }
  const std::vector<ControlPoint> points{{10.5, Eigen::Vector3d::Zero(), 2}, {12.5, Eigen::Vector3d::Zero(), 3}};
  try {
    control_point_errors(est, points, "cp.csv");
    FAIL() << "no error";
  } catch (const EvalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cp.csv:3"), std::string::npos) << what;
    EXPECT_NE(what.find("control point 2"), std::string::npos) << what;
    EXPECT_NE(what.find("outside"), std::string::npos) << what;
  }
  EXPECT_THROW(interpolate_position(est, 9.99), EvalError);
}

TEST(Association, NearestStampWithinMaxDiff) {
  const Trajectory gt = make_gt(200, 0.01);  // 100 Hz, 0 .. 1.99 s
  Trajectory est;
  for (std::size_t i = 0; i < 200; i += 10) {  // 10 Hz with a 4 ms offset, same positions
    est.stamps.push_back(gt.stamps[i] + 0.004);
    est.poses.push_back(gt.poses[i]);
  }
  est.stamps.push_back(5.0);  // beyond the ground truth: dropped
  est.poses.push_back(gt.poses.back());
  const AssociatedPair pair = associate(gt, est, 0.01);
  EXPECT_EQ(pair.est.size(), 20u);
  EXPECT_NEAR(compute_stats(ape_translation(pair.ref, pair.est)).max, 0.0, 1e-12);
  EXPECT_NEAR(pair.ref.stamps[3], 0.3, 1e-12);
  // 6 ms offset: the nearest gt stamp is the next one (4 ms away), so the pose differs by one step.
  for (double& t : est.stamps) t += 0.002;
  const AssociatedPair shifted = associate(gt, est, 0.01);
  EXPECT_NEAR(shifted.ref.stamps[3], 0.31, 1e-12);
  // Estimate 10 s after the ground truth with 10 ms max difference: nothing associates.
  for (double& t : est.stamps) t += 10.0;
  EXPECT_THROW(associate(gt, est, 0.01), EvalError);
}

TEST(Association, ShorterTrajectoryDrivesTheSearchAsInEvo) {
  // gt shorter than est: each gt stamp takes its nearest est stamp (which may repeat est poses).
  Trajectory gt, est;
  for (int i = 0; i < 3; ++i) {
    gt.stamps.push_back(i * 1.0);
    gt.poses.emplace_back();
  }
  for (int i = 0; i < 7; ++i) {
    est.stamps.push_back(i * 0.4);
    est.poses.emplace_back();
    est.poses.back().p_G_I.x() = i;
  }
  const AssociatedPair pair = associate(gt, est, 0.25);  // 0 -> 0.0, 1 -> 0.8, 2 -> 2.0
  ASSERT_EQ(pair.est.size(), 3u);
  EXPECT_DOUBLE_EQ(pair.est.poses[1].p_G_I.x(), 2.0);
  EXPECT_DOUBLE_EQ(pair.est.poses[2].p_G_I.x(), 5.0);
}

}  // namespace
}  // namespace liuw::eval
