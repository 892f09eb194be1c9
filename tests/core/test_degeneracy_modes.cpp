// Degeneracy detection (eq. 15-17) on covariances with a known degenerate direction, and the mode switch
// (eq. 18-19) with its hysteresis.
#include <gtest/gtest.h>

#include <cmath>

#include "liuw/core/degeneracy.hpp"
#include "liuw/core/lidar_updater.hpp"
#include "liuw/core/mode_switch.hpp"
#include "liuw/core/so3.hpp"

using namespace liuw;

namespace {

using PoseCov = Eigen::Matrix<double, 6, 6>;

/// A pose covariance [rotation, position] with var_along along dir and var_other across.
PoseCov cov_with_position_variance(const Eigen::Vector3d& dir, double var_along, double var_other) {
  PoseCov P = PoseCov::Identity() * 1e-6;
  const Eigen::Vector3d d = dir.normalized();
  P.block<3, 3>(3, 3) = var_other * Eigen::Matrix3d::Identity() + (var_along - var_other) * d * d.transpose();
  return P;
}

}  // namespace

DegeneracyConfig paper_scale() {
  DegeneracyConfig cfg;
  cfg.matrix = DegeneracyMatrix::kBtB;
  cfg.normalization = EigenNormalization::kSqrt;
  cfg.combine = DegeneracyCombine::kOr;
  cfg.threshold_p = 0.05;
  cfg.threshold_r = 0.003;
  return cfg;
}

TEST(Degeneracy, FindsDirectionAndMagnitude) {
  DegeneracyConfig cfg = paper_scale();  // BtB, sqrt, or, D_p = 0.05
  const Eigen::Vector3d dir(1.0, 0.2, 0.0);
  const DegeneracyResult d = detect_degeneracy(cov_with_position_variance(dir, 0.2, 1e-4), cfg);
  // M = B^T B: eigenvalues are variances squared, and "sqrt" brings them back to 0.2 m^2.
  EXPECT_NEAR(d.sigma_p_max(), 0.2, 1e-9);
  EXPECT_NEAR(std::abs(d.V_p.col(0).dot(dir.normalized())), 1.0, 1e-9);
  EXPECT_TRUE(d.degenerate_p);
  EXPECT_FALSE(d.degenerate_r);
  EXPECT_TRUE(d.degenerate);
  EXPECT_GE(d.sigma_p(0), d.sigma_p(1));
  EXPECT_GE(d.sigma_p(1), d.sigma_p(2));
}

TEST(Degeneracy, NormalisationAndCombineOptions) {
  const PoseCov P = cov_with_position_variance(Eigen::Vector3d::UnitX(), 0.1, 0.01);
  DegeneracyConfig cfg = paper_scale();
  cfg.normalization = EigenNormalization::kNone;
  EXPECT_NEAR(detect_degeneracy(P, cfg).sigma_p_max(), 0.01, 1e-12);  // 0.1^2
  cfg.normalization = EigenNormalization::kTrace;  // share of the largest standard-variance axis: 0.1 / (0.1 + 0.01 + 0.01)
  EXPECT_NEAR(detect_degeneracy(P, cfg).sigma_p_max(), 0.1 / 0.12, 1e-9);
  // trace with D_p = 0.7: anisotropy matters, not the absolute size.
  DegeneracyConfig aniso;
  aniso.matrix = DegeneracyMatrix::kBtB;
  aniso.normalization = EigenNormalization::kTrace;
  aniso.threshold_p = 0.7;
  EXPECT_TRUE(detect_degeneracy(cov_with_position_variance(Eigen::Vector3d::UnitY(), 5e-5, 1e-6), aniso).degenerate);
  EXPECT_FALSE(detect_degeneracy(cov_with_position_variance(Eigen::Vector3d::UnitY(), 2e-6, 1e-6), aniso).degenerate);
  // The default (B, sqrt, D_p = 0.010 m, translation): the largest position std, whatever the others are.
  EXPECT_TRUE(detect_degeneracy(cov_with_position_variance(Eigen::Vector3d::UnitY(), 0.02 * 0.02, 1e-6), DegeneracyConfig{}).degenerate);
  EXPECT_FALSE(detect_degeneracy(cov_with_position_variance(Eigen::Vector3d::UnitY(), 0.008 * 0.008, 1e-8), DegeneracyConfig{}).degenerate);
  EXPECT_NEAR(detect_degeneracy(cov_with_position_variance(Eigen::Vector3d::UnitY(), 0.02 * 0.02, 1e-6), DegeneracyConfig{}).sigma_p_max(), 0.02, 1e-9);
  cfg.matrix = DegeneracyMatrix::kB;
  cfg.normalization = EigenNormalization::kNone;
  EXPECT_NEAR(detect_degeneracy(P, cfg).sigma_p_max(), 0.1, 1e-12);
  cfg = paper_scale();
  cfg.combine = DegeneracyCombine::kAnd;  // translation degenerate, rotation not: "and" says not degenerate
  EXPECT_FALSE(detect_degeneracy(P, cfg).degenerate);
  cfg.combine = DegeneracyCombine::kOr;
  EXPECT_TRUE(detect_degeneracy(P, cfg).degenerate);
  const DegeneracyResult small = detect_degeneracy(cov_with_position_variance(Eigen::Vector3d::UnitX(), 1e-3, 1e-4), cfg);
  EXPECT_FALSE(small.degenerate);
}

// map.drift_scan's shape against its closed form: along each axis of the scan's position information
// sigma^4 / threshold_p^2 (sigma^2 = 1 / lambda, capped at threshold_p^2), nothing along LIW's projected axis.
TEST(WeakAxisDrift, IsTheScanVarianceSquaredOverTheThresholdAlongEachAxis) {
  const double tp = 0.01;  // LIW's entry level: 1e4 / m^2 of information
  const Eigen::Matrix3d R = so3::Exp(Eigen::Vector3d(0.3, -0.2, 0.9));
  const Eigen::Vector3d lambda(2.0e5, 2.5e4, 100.0);  // structured, weak, degenerate (capped)
  const Eigen::Matrix3d A = R * lambda.asDiagonal() * R.transpose();
  Eigen::Vector3d expected;
  for (int i = 0; i < 3; ++i) {
    const double var = std::min(1.0 / lambda(i), tp * tp);
    expected(i) = var * var / (tp * tp);
  }
  const Eigen::Matrix3d C = weak_axis_drift(A, tp, Eigen::Vector3d::Zero());
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(R.col(i).dot(C * R.col(i)), expected(i), 1e-12 * expected.maxCoeff()) << "axis " << i;
  }
  EXPECT_NEAR((C - R * expected.asDiagonal() * R.transpose()).norm(), 0.0, 1e-12 * expected.maxCoeff());
  EXPECT_NEAR(expected(2), tp * tp, 1e-18) << "at or beyond LIW's level the drift is threshold_p^2 per unit";
  EXPECT_LT(expected(0) / expected(1), 0.02) << "a structured axis drifts (8x the information) 64x less";
  // In LIW the projected axis is the wheel's: none of it.
  const Eigen::Matrix3d C_liw = weak_axis_drift(A, tp, R.col(2));
  EXPECT_NEAR(R.col(2).dot(C_liw * R.col(2)), 0.0, 1e-15);
  EXPECT_NEAR(R.col(1).dot(C_liw * R.col(1)), expected(1), 1e-12 * expected(1));
  // No information at all: every axis at the cap.
  EXPECT_NEAR((weak_axis_drift(Eigen::Matrix3d::Zero(), tp, Eigen::Vector3d::Zero()) -
               tp * tp * Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
}

// The map's drift per metre (map.drift_rot on roll and pitch, map.drift_yaw on yaw about G's vertical, map.drift_pos)
// against its closed form: common to the map anchor (in G) and the pose (its rotation in the body frame).
TEST(MapDrift, RollPitchYawAndPositionRandomWalksPerMetre) {
  Config cfg;
  cfg.map.drift_rot = 5e-4;
  cfg.map.drift_yaw = 1e-4;
  cfg.map.drift_pos = 1e-3;
  const LidarUpdater lidar(cfg);  // no scan registered yet: no drift_scan
  FilterState b;
  b.x.R_G_I = so3::Exp(Eigen::Vector3d(0.1, -0.05, 1.2));
  b.x.p_G_ref = Eigen::Vector3d(1.0, 2.0, 0.5);
  b.x.p_G_I = b.x.p_G_ref + Eigen::Vector3d(3.0, 4.0, 0.0);  // 5 m since the last epoch
  FilterState still = b;
  lidar.advance_anchor(still, false);  // not building the map: no drift
  EXPECT_EQ(still.P.norm(), 0.0);
  lidar.advance_anchor(b, true);
  const double d = 5.0;
  const Eigen::Vector3d q_rot(cfg.map.drift_rot * cfg.map.drift_rot * d, cfg.map.drift_rot * cfg.map.drift_rot * d,
                              cfg.map.drift_yaw * cfg.map.drift_yaw * d);
  const Eigen::Matrix3d Q_G = q_rot.asDiagonal();
  const Eigen::Matrix3d R_I_G = b.x.R_G_I.transpose();
  const double tol = 1e-18;
  EXPECT_LT((b.P.block<3, 3>(idx::kRotGM, idx::kRotGM) - Q_G).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((b.P.block<3, 3>(idx::kRot, idx::kRot) - R_I_G * Q_G * R_I_G.transpose()).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((b.P.block<3, 3>(idx::kRot, idx::kRotGM) - R_I_G * Q_G).cwiseAbs().maxCoeff(), tol);
  const Eigen::Matrix3d Q_p = cfg.map.drift_pos * cfg.map.drift_pos * d * Eigen::Matrix3d::Identity();
  for (const int a : {idx::kPos, idx::kPosGM}) {
    for (const int c : {idx::kPos, idx::kPosGM}) EXPECT_LT((b.P.block<3, 3>(a, c) - Q_p).cwiseAbs().maxCoeff(), tol);
  }
  // The yaw (G's z) drifts drift_yaw^2 per metre, roll and pitch drift_rot^2: 25x apart here.
  EXPECT_NEAR(b.P(idx::kRotGM + 2, idx::kRotGM + 2) / b.P(idx::kRotGM, idx::kRotGM), 0.04, 1e-12);
  EXPECT_EQ(b.x.p_G_ref, b.x.p_G_I);  // the anchor's reference moved to the robot
  // Common to the map and the pose registered to it: the pose relative to the map gains nothing (the scan
  // covariance's T, the LiDAR rows' own parametrisation).
  EXPECT_LT(lidar.scan_covariance(b).cwiseAbs().maxCoeff(), 1e-18);
  // Independently of the covariance's layout: the error-state's third anchor-rotation component turns the map about
  // G's vertical (its heading moves, its tilt does not), the first tilts it (State::boxplus).
  StateVec dx = StateVec::Zero();
  dx(idx::kRotGM + 2) = 0.01;
  const Eigen::Matrix3d R_yawed = b.x.boxplus(dx).R_G_M;
  EXPECT_NEAR(std::atan2(R_yawed(1, 0), R_yawed(0, 0)), 0.01, 1e-12);
  EXPECT_NEAR(R_yawed(2, 2), 1.0, 1e-12);
  dx.setZero();
  dx(idx::kRotGM) = 0.01;
  const Eigen::Matrix3d R_tilted = b.x.boxplus(dx).R_G_M;
  EXPECT_NEAR(std::acos(R_tilted(2, 2)), 0.01, 1e-9);
}

// LIW's exit level and the wheel scale's teaching level (wheel.teach_ratio) are the same test at two ratios of the
// threshold, on the axes degeneracy.combine names.
TEST(ModeSwitch, ExitAndTeachingLevelsAreRatiosOfTheThreshold) {
  DegeneracyConfig deg;  // B, sqrt, translation, threshold_p 0.0134
  ModeConfig modes;      // exit_ratio 0.8
  const ModeSwitch ms(UwbConfig{}, WheelConfig{}, deg, modes);
  DegeneracyResult d;
  d.sigma_r = Eigen::Vector3d::Constant(1.0);  // ignored by "translation"
  for (const double sigma : {0.005, 0.009, 0.0105, 0.011, 0.02}) {
    d.sigma_p = Eigen::Vector3d(sigma, 1e-3, 1e-3);
    EXPECT_EQ(ms.clear_of_degeneracy(d), sigma < 0.8 * deg.threshold_p) << sigma;
    EXPECT_EQ(ms.below(d, WheelConfig{}.teach_ratio), sigma < 0.6 * deg.threshold_p) << sigma;
  }
}

TEST(ModeSwitch, LiuLioLiwWithHysteresis) {
  UwbConfig uwb;
  uwb.sphere_center = Eigen::Vector3d(13.963, 0.0, 2.249);
  uwb.sphere_radius = 21.0;
  WheelConfig wheel;
  DegeneracyConfig deg = paper_scale();
  ModeConfig modes;  // margin 0.5, min_scans 3
  modes.exit_ratio = 0.5;
  ModeSwitch ms(uwb, wheel, deg, modes);
  DegeneracyResult ok;
  ok.sigma_p = Eigen::Vector3d(1e-4, 1e-4, 1e-4);
  ok.sigma_r = Eigen::Vector3d(1e-5, 1e-5, 1e-5);
  DegeneracyResult bad = ok;
  bad.sigma_p(0) = 0.08;
  bad.degenerate_p = bad.degenerate = true;
  EXPECT_EQ(ms.update({11.49, 0, 0.97}, ok), Mode::kLIU);
  // Leaving the sphere: LIO only after min_scans consecutive scans outside.
  const Eigen::Vector3d out(13.963 + 21.5, 0, 2.249);
  EXPECT_EQ(ms.update(out, ok), Mode::kLIU);
  EXPECT_EQ(ms.update(out, ok), Mode::kLIU);
  EXPECT_EQ(ms.update(out, ok), Mode::kLIO);
  // Degenerate outside: LIW after 3 scans; a single non-degenerate scan does not switch back.
  ms.update(out, bad);
  ms.update(out, bad);
  EXPECT_EQ(ms.update(out, bad), Mode::kLIW);
  DegeneracyResult mid = ok;
  mid.sigma_p(0) = 0.04;  // below D_p but above exit_ratio * D_p: stay in LIW
  for (int i = 0; i < 5; ++i) EXPECT_EQ(ms.update(out, mid), Mode::kLIW);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(ms.update(out, ok), Mode::kLIW);
  EXPECT_EQ(ms.update(out, ok), Mode::kLIO);
  // Just inside r_max but not past the margin: still outside.
  const Eigen::Vector3d edge(13.963 + 20.8, 0, 2.249);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(ms.update(edge, ok), Mode::kLIO);
  // Without the wheel there is no LIW.
  WheelConfig no_wheel;
  no_wheel.enabled = false;
  ModeSwitch ms2(uwb, no_wheel, deg, modes);
  ms2.update(out, bad);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(ms2.update(out, bad), Mode::kLIO);
}
