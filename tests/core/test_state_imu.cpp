// State manifold operations and IMU propagation (eq. 1-2): analytic F_x / F_w against finite differences,
// a noise-free analytic drive, a stationary level IMU, and the block covariance propagation against dense.
#include <gtest/gtest.h>

#include <random>

#include "random_state.hpp"

#include "liuw/core/imu_propagator.hpp"
#include "liuw/core/so3.hpp"
#include "liuw/core/state.hpp"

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
