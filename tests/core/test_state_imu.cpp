// State manifold operations and IMU propagation (eq. 1-2): analytic F_x / F_w against finite differences,
// a noise-free analytic drive, a stationary level IMU, and the block covariance propagation against dense.
#include <gtest/gtest.h>

#include <optional>
#include <random>
#include <utility>

#include "random_state.hpp"

#include "liuw/core/imu_propagator.hpp"
#include "liuw/core/so3.hpp"
#include "liuw/core/state.hpp"
#include "liuw/core/static_initializer.hpp"
#include "liuw/core/config.hpp"

using namespace liuw;

namespace {

using test::random_state;

}  // namespace

TEST(State, BoxplusBoxminusRoundTrip) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 0.3);
  for (int k = 0; k < 10; ++k) {
    const State x = random_state(rng);
    StateVec d;
    for (int i = 0; i < kStateDim; ++i) d(i) = n(rng);
    EXPECT_NEAR((x.boxplus(d).boxminus(x) - d).norm(), 0.0, 1e-10);
  }
}

TEST(State, BoxminusJacobianFiniteDifference) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 0.4);
  const State x0 = random_state(rng);
  StateVec d0;
  for (int i = 0; i < kStateDim; ++i) d0(i) = n(rng);
  const State x = x0.boxplus(d0);
  const StateVec e = x.boxminus(x0);
  const StateMat J = boxminus_jacobian(e);
  const double h = 1e-6;
  for (int k = 0; k < kStateDim; ++k) {
    StateVec dk = StateVec::Zero();
    dk(k) = h;
    const StateVec col = (x.boxplus(dk).boxminus(x0) - x.boxplus(-dk).boxminus(x0)) / (2 * h);
    EXPECT_NEAR((col - J.col(k)).norm(), 0.0, 1e-7) << "column " << k;
  }
}

// Moving the anchor's reference point is a change of parametrisation only: the true map (the anchor applied to a map
// point) is the same for an error dx about the old point and F dx about the new one, and P transforms as F P F^T.
TEST(State, MovingTheAnchorReferenceKeepsTheTrueMap) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1e-5);  // small: the change is exact to first order
  const State x = random_state(rng);
  StateVec dx;
  for (int i = 0; i < kStateDim; ++i) dx(i) = n(rng);
  State y = x;
  StateMat P = StateMat::Identity();
  const Eigen::Vector3d new_ref = x.p_G_ref + Eigen::Vector3d(30.0, -5.0, 2.0);
  move_anchor_reference(y, P, new_ref);
  EXPECT_EQ(y.p_G_ref, new_ref);
  EXPECT_EQ(y.R_G_M, x.R_G_M);
  // F from P' = F I F^T = F F^T; rebuild F directly and map dx.
  StateMat F = StateMat::Identity();
  F.block<3, 3>(idx::kPosGM, idx::kRotGM) = -so3::hat(new_ref - x.p_G_ref);
  EXPECT_NEAR((P - F * F.transpose()).norm(), 0.0, 1e-12);
  const StateVec dy = F * dx;
  for (const Eigen::Vector3d& m : {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-40, 7, 0.5)}) {
    const Eigen::Vector3d a = x.boxplus(dx).map_to_G(m), b = y.boxplus(dy).map_to_G(m);
    EXPECT_LT((a - b).norm(), 1e-8) << "second-order terms only";
    EXPECT_GT((a - x.map_to_G(m)).norm(), 1e-5) << "the error must move the map, or the test proves nothing";
  }
}

TEST(ImuPropagation, JacobiansFiniteDifference) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const State x = random_state(rng);
    const Eigen::Vector3d gyro(0.3, -0.5, 0.8), accel(0.5, -0.2, 9.7);
    const double dt = (trial == 0) ? 0.005 : 0.05;
    const StateMat F = propagation_jacobian(x, gyro, accel, dt);
    const NoiseJacobian G = noise_jacobian(x, gyro, accel, dt);
    const State y = propagate_mean(x, gyro, accel, dt);
    const double h = 1e-6;
    for (int k = 0; k < kStateDim; ++k) {
      StateVec dk = StateVec::Zero();
      dk(k) = h;
      const StateVec col = (propagate_mean(x.boxplus(dk), gyro, accel, dt).boxminus(y) -
                            propagate_mean(x.boxplus(-dk), gyro, accel, dt).boxminus(y)) / (2 * h);
      EXPECT_NEAR((col - F.col(k)).norm(), 0.0, 1e-7) << "F_x column " << k << " dt " << dt;
    }
    // Noise: n_g and n_a are subtracted from the measured inputs; n_bg, n_ba are added to the biases.
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(k) * h;
      const StateVec cg = (propagate_mean(x, gyro - e, accel, dt).boxminus(y) -
                           propagate_mean(x, gyro + e, accel, dt).boxminus(y)) / (2 * h);
      EXPECT_NEAR((cg - G.col(k)).norm(), 0.0, 1e-7) << "F_w n_g " << k;
      const StateVec ca = (propagate_mean(x, gyro, accel - e, dt).boxminus(y) -
                           propagate_mean(x, gyro, accel + e, dt).boxminus(y)) / (2 * h);
      EXPECT_NEAR((ca - G.col(3 + k)).norm(), 0.0, 1e-7) << "F_w n_a " << k;
    }
    EXPECT_EQ(G.col(6 + 1)(idx::kBg + 1), 1.0);
    EXPECT_EQ(G.col(9 + 2)(idx::kBa + 2), 1.0);
  }
}

TEST(ImuPropagation, BlockCovarianceEqualsDense) {
  std::mt19937 rng(4);
  const State x = random_state(rng);
  Eigen::Matrix<double, kStateDim, kStateDim> A = Eigen::Matrix<double, kStateDim, kStateDim>::Random();
  StateMat P = A * A.transpose() + StateMat::Identity();
  const Eigen::Vector3d gyro(0.1, 0.2, -0.3), accel(0.2, 0.1, 9.8);
  ImuConfig noise;
  const double dt = 0.005;
  const StateMat F = propagation_jacobian(x, gyro, accel, dt);
  const NoiseJacobian G = noise_jacobian(x, gyro, accel, dt);
  const StateMat P_dense = F * P * F.transpose() + G * noise_variances(noise, dt).asDiagonal() * G.transpose();
  State xb = x;
  propagate(xb, P, gyro, accel, dt, noise);
  EXPECT_NEAR((P - P_dense).norm() / P_dense.norm(), 0.0, 1e-13);
}

// An analytic drive: R_G_I(t) = R0 Exp(axis psi(t)), p(t) smooth; gyro and specific force in closed form.
struct AnalyticDrive {
  Eigen::Matrix3d R0 = so3::Exp(Eigen::Vector3d(0.1, -0.2, 0.3));
  Eigen::Vector3d axis = Eigen::Vector3d(0.2, 0.3, 1.0).normalized();
  Eigen::Vector3d g{0, 0, -9.81};
  double psi(double t) const { return 0.5 * std::sin(0.7 * t) + 0.1 * t; }
  double dpsi(double t) const { return 0.35 * std::cos(0.7 * t) + 0.1; }
  Eigen::Matrix3d R(double t) const { return R0 * so3::Exp(axis * psi(t)); }
  Eigen::Vector3d p(double t) const { return {2.0 * std::sin(0.3 * t), 1.5 * std::cos(0.2 * t), 0.3 * t + 0.1 * std::sin(t)}; }
  Eigen::Vector3d v(double t) const { return {0.6 * std::cos(0.3 * t), -0.3 * std::sin(0.2 * t), 0.3 + 0.1 * std::cos(t)}; }
  Eigen::Vector3d a(double t) const { return {-0.18 * std::sin(0.3 * t), -0.06 * std::cos(0.2 * t), -0.1 * std::sin(t)}; }
  Eigen::Vector3d gyro(double t) const { return axis * dpsi(t); }  // fixed axis: body rate = psi' axis
  Eigen::Vector3d accel(double t) const { return R(t).transpose() * (a(t) - g); }
};

TEST(ImuPropagation, NoiseFreeAnalyticDriveWithinOneMillimetre) {
  AnalyticDrive d;
  State x;
  x.R_G_I = d.R(0);
  x.p_G_I = d.p(0);
  x.v_G_I = d.v(0);
  x.g_G = d.g;
  StateMat P = StateMat::Identity() * 1e-6;
  ImuConfig noise;
  const double dt = 1.0 / 200.0;
  for (int i = 0; i < 2000; ++i) {
    const double t0 = i * dt, t1 = (i + 1) * dt;
    propagate(x, P, 0.5 * (d.gyro(t0) + d.gyro(t1)), 0.5 * (d.accel(t0) + d.accel(t1)), dt, noise);
  }
  EXPECT_LT((x.p_G_I - d.p(10.0)).norm(), 1e-3);
  EXPECT_LT(so3::Log(d.R(10.0).transpose() * x.R_G_I).norm(), 1e-4);
  EXPECT_LT((x.v_G_I - d.v(10.0)).norm(), 1e-3);
  EXPECT_TRUE(P.allFinite());
}

TEST(ImuPropagation, StationaryLevelImuStaysPut) {
  State x;
  x.p_G_I = Eigen::Vector3d(11.49, -0.019, 0.971);
  StateMat P = StateMat::Identity() * 1e-6;
  ImuConfig noise;
  for (int i = 0; i < 2000; ++i) propagate(x, P, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81), 0.005, noise);
  EXPECT_LT((x.p_G_I - Eigen::Vector3d(11.49, -0.019, 0.971)).norm(), 1e-9);
  EXPECT_LT(x.v_G_I.norm(), 1e-9);
  EXPECT_LT(so3::Log(x.R_G_I).norm(), 1e-12);
  // The covariance grows (random walk of the accel noise) and stays symmetric.
  EXPECT_GT(P(idx::kPos, idx::kPos), 1e-6);
  EXPECT_NEAR((P - P.transpose()).norm(), 0.0, 1e-12);
}

// The initial belief at rest: roll and pitch come from gravity, so a horizontal accelerometer bias is tilt. The
// prior must say so (hat(f_I) dtheta + db_a has no variance), or standing still would shrink the tilt's variance
// below the bias's while the true tilt error is the bias over g (test against the closed form of that relation).
TEST(StaticInitializerPrior, TiltAndAccelBiasAreOneUncertainty) {
  Config cfg;
  cfg.init.accel_bias_std = 0.02;
  cfg.init.rot_std = 0.001;  // below accel_bias_std / g: the bias sets the tilt's std
  cfg.init.yaw_std = 0.005;
  StaticInitializer init(cfg);
  const Eigen::Vector3d f_I = so3::Exp(Eigen::Vector3d(0.03, -0.02, 0.4)).transpose() * Eigen::Vector3d(0, 0, 9.81);
  ImuSample s;
  s.gyro.setZero();
  s.accel = f_I;
  StaticInitializer::Status st = StaticInitializer::Status::kWaiting;
  for (int k = 0; k < 400 && st != StaticInitializer::Status::kDone; ++k) {
    s.t = 0.005 * k;
    st = init.add(s);
  }
  ASSERT_EQ(st, StaticInitializer::Status::kDone);
  const StateMat& P = init.result().P;
  // C = (I - u u^T) [hat(f_I), I] maps [dtheta, db_a] to the horizontal specific force that rest observes; its
  // variance is zero (along gravity the bias is the norm's residual, not tilt).
  const Eigen::Vector3d u_f = f_I.normalized();
  const Eigen::Matrix3d Ph = Eigen::Matrix3d::Identity() - u_f * u_f.transpose();
  Eigen::Matrix<double, 3, 6> C;
  C << Ph * so3::hat(f_I), Ph;
  Eigen::Matrix<double, 6, 6> Prb;
  Prb << P.block<3, 3>(idx::kRot, idx::kRot), P.block<3, 3>(idx::kRot, idx::kBa),
      P.block<3, 3>(idx::kBa, idx::kRot), P.block<3, 3>(idx::kBa, idx::kBa);
  EXPECT_LT((C * Prb * C.transpose()).norm(), 1e-12);
  // Marginals: tilt std = accel_bias_std / g on both horizontal axes, yaw_std about gravity.
  const Eigen::Vector3d u = f_I.normalized();
  const Eigen::Vector3d h = u.cross(Eigen::Vector3d::UnitX()).normalized();
  EXPECT_NEAR(std::sqrt(h.dot(P.block<3, 3>(idx::kRot, idx::kRot) * h)), 0.02 / 9.81, 1e-9);
  EXPECT_NEAR(std::sqrt(u.dot(P.block<3, 3>(idx::kRot, idx::kRot) * u)), 0.005, 1e-9);
  // With rot_std above accel_bias_std / g, the rest is independent tilt.
  cfg.init.rot_std = 0.004;
  StaticInitializer init2(cfg);
  st = StaticInitializer::Status::kWaiting;
  for (int k = 0; k < 400 && st != StaticInitializer::Status::kDone; ++k) {
    s.t = 0.005 * k;
    st = init2.add(s);
  }
  ASSERT_EQ(st, StaticInitializer::Status::kDone);
  EXPECT_NEAR(std::sqrt(h.dot(init2.result().P.block<3, 3>(idx::kRot, idx::kRot) * h)), 0.004, 1e-9);
}

namespace {
/// Feeds `seconds` of a still IMU whose accelerometer reads `f_I` and returns the last status.
StaticInitializer::Status feed_rest(StaticInitializer& init, const Eigen::Vector3d& f_I, double seconds = 2.0) {
  ImuSample s;
  s.gyro = Eigen::Vector3d(1e-3, -2e-3, 5e-4);
  s.accel = f_I;
  StaticInitializer::Status st = StaticInitializer::Status::kWaiting;
  for (int k = 0; k * 0.005 <= seconds && st != StaticInitializer::Status::kDone; ++k) {
    s.t = 0.005 * k;
    st = init.add(s);
  }
  return st;
}
const Eigen::Vector3d kRestTilted = so3::Exp(Eigen::Vector3d(0.02, -0.03, 0.0)).transpose() * Eigen::Vector3d(0, 0, 9.81);
}  // namespace

// An IMU in m/s^2 is used as it is.
TEST(StaticInitializerUnits, MetresPerSecondSquaredUnscaled) {
  Config cfg;
  StaticInitializer init(cfg);
  ASSERT_EQ(feed_rest(init, kRestTilted), StaticInitializer::Status::kDone);
  EXPECT_EQ(init.accel_scale(), 1.0);
  EXPECT_FALSE(init.accel_scale_detected());
  EXPECT_NEAR(init.gravity_norm(), 9.81, 1e-9);
}

// An IMU that reports in g (every acceleration / 9.81, as Livox's built-in IMU does) is recognised at rest: the
// scale is standard gravity, the initial belief the same as with m/s^2 (up to 9.81 vs 9.80665 along gravity).
TEST(StaticInitializerUnits, GUnitsDetectedAndScaled) {
  Config cfg;
  StaticInitializer in_ms2(cfg), in_g(cfg);
  ASSERT_EQ(feed_rest(in_ms2, kRestTilted), StaticInitializer::Status::kDone);
  ASSERT_EQ(feed_rest(in_g, kRestTilted / 9.81), StaticInitializer::Status::kDone);
  EXPECT_EQ(in_g.accel_scale(), kStandardGravity);
  EXPECT_TRUE(in_g.accel_scale_detected());
  EXPECT_NEAR(in_g.gravity_norm(), kStandardGravity, 1e-9);
  EXPECT_NEAR((in_g.last_sample().accel - kRestTilted * kStandardGravity / 9.81).norm(), 0.0, 1e-9);
  EXPECT_LT(so3::Log(in_g.result().x.R_G_I.transpose() * in_ms2.result().x.R_G_I).norm(), 1e-9);
  // The bias absorbs 9.81 - 9.80665 along gravity, nothing horizontally.
  EXPECT_NEAR(in_g.result().x.b_a.norm(), 9.81 - kStandardGravity, 1e-9);
  EXPECT_NE(in_g.units_note().find("imu.accel_scale: 9.80665"), std::string::npos) << in_g.units_note();
}

// imu.accel_scale given: used without detection (here a driver in g made explicit).
TEST(StaticInitializerUnits, GivenScaleIsUsed) {
  Config cfg;
  cfg.imu.accel_scale = 9.81;
  StaticInitializer init(cfg);
  ASSERT_EQ(feed_rest(init, kRestTilted / 9.81), StaticInitializer::Status::kDone);
  EXPECT_EQ(init.accel_scale(), 9.81);
  EXPECT_FALSE(init.accel_scale_detected());
  EXPECT_NEAR(init.result().x.b_a.norm(), 0.0, 1e-9);
}

// Anything else implausible stops with an error that says what was measured and which keys to look at: half of
// gravity (neither unit), and an IMU in m/s^2 wrongly declared in g.
TEST(StaticInitializerUnits, ImplausibleGravityThrows) {
  Config cfg;
  for (const auto& [f, scale] : {std::pair<Eigen::Vector3d, std::optional<double>>{kRestTilted * 0.5, std::nullopt},
                                 {kRestTilted, kStandardGravity}}) {
    cfg.imu.accel_scale = scale;
    StaticInitializer init(cfg);
    try {
      feed_rest(init, f);
      ADD_FAILURE() << "no error for |accel| = " << f.norm();
    } catch (const ImuUnitsError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("imu.accel_scale"), std::string::npos) << m;
      EXPECT_NE(m.find("imu.gravity"), std::string::npos) << m;
      EXPECT_NE(m.find("/imu/data"), std::string::npos) << m;
    }
  }
  // Within imu.gravity_tolerance (15 %) it initialises: a local gravity of 9.78 against 9.81.
  cfg.imu.accel_scale.reset();
  StaticInitializer ok(cfg);
  EXPECT_EQ(feed_rest(ok, kRestTilted * (9.78 / 9.81)), StaticInitializer::Status::kDone);
}
