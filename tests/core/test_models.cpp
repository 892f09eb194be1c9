// Every analytic measurement Jacobian against central finite differences through the state's boxplus:
// LiDAR point-to-plane (eq. 14), UWB tag position and range (eq. 6, 8-9), wheel NHC velocity (eq. 12).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "random_state.hpp"

#include "liuw/core/lidar_model.hpp"
#include "liuw/core/so3.hpp"
#include "liuw/core/uwb_model.hpp"
#include "liuw/core/wheel_delayed_model.hpp"
#include "liuw/core/wheel_model.hpp"

using namespace liuw;

namespace {

using test::random_state;

/// Central difference of f(x (+) h e_k) over the listed 3-blocks.
template <int M, typename F>
Eigen::Matrix<double, M, Eigen::Dynamic> numeric_jacobian(const State& x, const std::vector<int>& blocks, F f) {
  Eigen::Matrix<double, M, Eigen::Dynamic> J(M, 3 * blocks.size());
  const double h = 1e-6;
  for (size_t b = 0; b < blocks.size(); ++b)
    for (int k = 0; k < 3; ++k) {
      StateVec d = StateVec::Zero();
      d(blocks[b] + k) = h;
      J.col(static_cast<Eigen::Index>(3 * b) + k) = (f(x.boxplus(d)) - f(x.boxplus(-d))) / (2 * h);
    }
  return J;
}

}  // namespace

TEST(LidarModel, PointToPlaneJacobian) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 10; ++trial) {
    const State x = random_state(rng);
    const Eigen::Vector3d p_L(3.0 + trial, -1.0, 0.5 * trial);
    Plane pl;
    pl.n = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    pl.d = -2.0;
    Eigen::Matrix<double, 1, 12> H;
    point_to_plane(x, p_L, pl, &H);
    const auto J = numeric_jacobian<1>(x, {idx::kRot, idx::kPos, idx::kRotIL, idx::kPosIL}, [&](const State& s) {
      return Eigen::Matrix<double, 1, 1>(point_to_plane(s, p_L, pl, nullptr));
    });
    EXPECT_NEAR((H - J).norm(), 0.0, 1e-6 * (1.0 + H.norm()));
  }
}

TEST(LidarModel, PlaneFitRecoversPlaneAndRejectsNonPlanar) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.0, 0.3, 1.0).normalized();
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d u(i * 0.1, (i % 2) * 0.2, 0.0);
    const Eigen::Vector3d q = u - n * (n.dot(u) + 1.5);  // project onto n.x + 1.5 = 0
    pts.push_back(q.cast<float>());
  }
  Plane pl;
  ASSERT_TRUE(fit_plane(pts.data(), 5, 0.01, pl));
  EXPECT_NEAR(std::abs(pl.n.dot(n)), 1.0, 1e-6);
  EXPECT_NEAR(std::abs(pl.d), 1.5, 1e-5);
  EXPECT_LT(pl.spread, 1e-6);
  // One neighbour 2 cm off: the plane's spread is the largest distance of a neighbour to the fitted plane.
  std::vector<Eigen::Vector3f> off = pts;
  off[2] += (n * 0.02).cast<float>();
  ASSERT_TRUE(fit_plane(off.data(), 5, 0.05, pl));
  double largest = 0.0;
  for (const auto& p : off) largest = std::max(largest, std::abs(pl.n.dot(p.cast<double>()) + pl.d));
  EXPECT_NEAR(pl.spread, largest, 1e-9);
  EXPECT_GT(pl.spread, 0.01);
  pts[2] += (n * 0.3).cast<float>();
  EXPECT_FALSE(fit_plane(pts.data(), 5, 0.05, pl));
}

TEST(UwbModel, TagPositionAndRangeJacobians) {
  std::mt19937 rng(22);
  for (int trial = 0; trial < 10; ++trial) {
    const State x = random_state(rng);
    RelativePose rel;
    rel.dR = so3::Exp(Eigen::Vector3d(0.01, -0.02, 0.03) * trial);
    rel.dp = Eigen::Vector3d(0.02, 0.01, -0.01) * trial;
    Eigen::Matrix<double, 3, 9> Hp;
    tag_position(x, rel, &Hp);
    const auto Jp = numeric_jacobian<3>(x, {idx::kRot, idx::kPos, idx::kPosIU},
                                        [&](const State& s) { return tag_position(s, rel, nullptr); });
    EXPECT_NEAR((Hp - Jp).norm(), 0.0, 1e-6 * (1.0 + Hp.norm()));
    const UwbRangeMeas m{Eigen::Vector3d(11.376, 1.694, 2.249), 5.0, rel, std::nullopt};
    Eigen::Matrix<double, 1, 9> Hr;
    predicted_range(x, m, &Hr);
    const auto Jr = numeric_jacobian<1>(x, {idx::kRot, idx::kPos, idx::kPosIU}, [&](const State& s) {
      return Eigen::Matrix<double, 1, 1>(predicted_range(s, m, nullptr));
    });
    EXPECT_NEAR((Hr - Jr).norm(), 0.0, 1e-6 * (1.0 + Hr.norm()));
  }
}

TEST(UwbModel, ChiSquareGateRejectsNlosOutlier) {
  State x;
  x.p_G_I = Eigen::Vector3d(12, 0, 1);
  StateMat P = StateMat::Identity() * 1e-4;
  UwbConfig cfg;
  const Eigen::Vector3d a(16.678, 1.769, 2.247);
  const double d = (x.p_G_I - a).norm();
  UwbRangeModel model(cfg, false, {{a, d + 0.01, RelativePose{}, std::nullopt}, {a, d + 1.2, RelativePose{}, std::nullopt}});
  NormalEquations ne;
  LinearizeContext ctx;
  ctx.P_prior = &P;
  ctx.x_prior = &x;
  RowCounts c = model.linearize(x, ctx, ne);
  EXPECT_EQ(c.used, 1);
  EXPECT_EQ(c.rejected, 1);
  EXPECT_EQ(ne.rows, 1);
  // Later iterations keep the first iteration's decision.
  ctx.iteration = 1;
  ne.clear();
  c = model.linearize(x, ctx, ne);
  EXPECT_EQ(c.used, 1);
  EXPECT_EQ(ne.rows, 1);
}

TEST(UwbModel, PositionGateRejectsOutlier) {
  State x;
  x.p_G_I = Eigen::Vector3d(12, 0, 1);
  StateMat P = StateMat::Identity() * 1e-4;
  UwbConfig cfg;
  const Eigen::Vector3d tag = x.p_G_I + x.R_G_I * x.p_I_U;
  UwbPositionModel model(cfg, false,
                         {{tag + Eigen::Vector3d(0.05, 0.0, 0.0), RelativePose{}},
                          {tag + Eigen::Vector3d(0.0, 2.0, 0.0), RelativePose{}}});
  NormalEquations ne;
  LinearizeContext ctx;
  ctx.P_prior = &P;
  ctx.x_prior = &x;
  const RowCounts c = model.linearize(x, ctx, ne);
  EXPECT_EQ(c.used, 1);
  EXPECT_EQ(c.rejected, 1);
  EXPECT_EQ(ne.rows, 3);
}

TEST(WheelDelayedModel, JacobianAndTheTiltOfTheDelay) {
  std::mt19937 rng(29);
  for (int trial = 0; trial < 10; ++trial) {
    const State x = random_state(rng);
    WheelDelayedMeas m;
    m.speed = 0.3;
    m.gyro = Eigen::Vector3d(0.05, -0.02, 0.1 + 0.03 * trial);
    m.dR = so3::Exp(Eigen::Vector3d(0.01, -0.02, 0.05 * trial));
    m.alpha = Eigen::Vector3d(0.02, -0.01, 9.81 * 0.3 * trial);
    m.L = 0.5 + 0.2 * trial;
    m.K = m.L * (Eigen::Matrix3d::Identity() + m.dR.transpose()) / 2.0;
    m.b_a_lin = x.b_a + Eigen::Vector3d(0.01, -0.02, 0.005);  // off the state: the bias term is exercised
    Eigen::Matrix<double, 1, 9> H;
    predicted_delayed_forward_speed(x, m, &H);
    const auto J = numeric_jacobian<1>(x, {idx::kRot, idx::kVel, idx::kBa}, [&](const State& s) {
      return Eigen::Matrix<double, 1, 1>(predicted_delayed_forward_speed(s, m, nullptr));
    });
    EXPECT_NEAR((H - J).norm(), 0.0, 1e-6 * (1.0 + H.norm())) << "trial " << trial;
  }
}

// The preintegration against a closed form: 2 s of a level drive accelerating at 0.1 m/s^2 along x while turning
// at 0.05 rad/s, extended epoch by epoch (10 Hz) from the exact trajectory; the prediction at the true state is the
// true forward speed at t_w, and a pitch error of 1 mrad in the state shows as g L 1e-3 = 0.0196 m/s.
TEST(WheelDelayedModel, PreintegrationOverEpochsGivesTheSpeedAtTheSampleTime) {
  const Eigen::Vector3d g(0.0, 0.0, -9.81);
  const double a = 0.1, w = 0.05, v0 = 0.3;
  auto R_at = [&](double t) -> Eigen::Matrix3d { return so3::Exp(Eigen::Vector3d(0.0, 0.0, w * t)); };
  auto v_at = [&](double t) -> Eigen::Vector3d { return R_at(t) * Eigen::Vector3d(v0 + a * t, 0.0, 0.0); };
  WheelDelayedMeas m;
  m.speed = v0;
  for (int e = 0; e < 20; ++e) {
    const double t0 = 0.1 * e, t1 = 0.1 * (e + 1);
    const Eigen::Matrix3d dR_e = R_at(t1).transpose() * R_at(t0);
    const Eigen::Vector3d dv_e = v_at(t1) - v_at(t0);
    // extend() takes the epoch's velocity change and the rotation: the trajectory is exact, so it is too.
    m.extend(dR_e, dv_e, R_at(t1), g, t1 - t0);
  }
  State x;
  x.R_G_I = R_at(2.0);
  x.v_G_I = v_at(2.0);
  x.g_G = g;
  const double z = predicted_delayed_forward_speed(x, m, nullptr);
  EXPECT_NEAR(z, v0, 2e-3) << "the forward speed at t_w = 0";
  State tilted = x;
  tilted.R_G_I = x.R_G_I * so3::Exp(Eigen::Vector3d(0.0, 1e-3, 0.0));
  // +1 mrad about y tips the forward axis down: the state's gravity then has a forward component the IMU did not
  // feel, and the speed the state implies 2 s earlier is g L 1e-3 lower.
  EXPECT_NEAR(predicted_delayed_forward_speed(tilted, m, nullptr) - z, -9.81 * 2.0 * 1e-3, 2e-4);
}

TEST(WheelModel, VelocityJacobianAndNhc) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 10; ++trial) {
    const State x = random_state(rng);
    WheelMeas m;
    m.gyro = Eigen::Vector3d(0.1, -0.2, 0.3 + 0.05 * trial);
    m.dR = so3::Exp(Eigen::Vector3d(0.0, 0.01, 0.02 * trial));
    m.dv = Eigen::Vector3d(0.01, -0.02, 0.0);
    Eigen::Matrix<double, 3, 15> H;
    predicted_wheel_velocity(x, m, &H);
    const auto J = numeric_jacobian<3>(x, {idx::kRot, idx::kVel, idx::kBg, idx::kRotIW, idx::kPosIW},
                                       [&](const State& s) { return predicted_wheel_velocity(s, m, nullptr); });
    EXPECT_NEAR((H - J).norm(), 0.0, 1e-6 * (1.0 + H.norm()));
  }
  // A vehicle driving straight along its own x axis with the wheel frame aligned: v_W = (speed, 0, 0).
  State x;
  x.R_G_I = so3::Exp(Eigen::Vector3d(0, 0, 0.7));
  x.v_G_I = x.R_G_I * Eigen::Vector3d(0.3, 0, 0);
  x.p_I_W = Eigen::Vector3d(-0.2, 0.0, -0.35);
  WheelMeas m;
  const Eigen::Vector3d v = predicted_wheel_velocity(x, m, nullptr);
  EXPECT_NEAR((v - Eigen::Vector3d(0.3, 0, 0)).norm(), 0.0, 1e-12);
  // Turning in place at 0.2 rad/s: the wheel origin 0.2 m behind the IMU moves sideways at 0.04 m/s... and
  // the IMU itself moves so that the wheel origin's lateral speed is what eq. (10) says.
  m.gyro = Eigen::Vector3d(0, 0, 0.2);
  x.v_G_I.setZero();
  const Eigen::Vector3d vt = predicted_wheel_velocity(x, m, nullptr);
  EXPECT_NEAR(vt.y(), 0.2 * -0.2, 1e-12);
}
