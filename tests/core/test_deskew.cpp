// Deskew (backward propagation to the scan end) against the closed form of a constant-rate motion, and the
// buffer-writing form against the value-returning one for any thread count.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "liuw/core/deskew.hpp"
#include "liuw/core/so3.hpp"

using namespace liuw;

namespace {

// Yaw rate w about z and velocity v along x of G, no acceleration: T_G_I(t) = (Rz(w t), v t).
constexpr double kW = 0.4, kV = 1.5;

ImuTrajectory constant_rate(double t0, int steps, double dt) {
  ImuTrajectory traj;
  for (int i = 0; i <= steps; ++i) {
    TrajectorySample s;
    s.t = t0 + dt * i;
    s.R_G_I = so3::Exp(Eigen::Vector3d(0, 0, kW * dt * i));
    s.p_G_I = Eigen::Vector3d(kV * dt * i, 0, 0);
    s.v_G_I = Eigen::Vector3d(kV, 0, 0);
    s.omega_I = Eigen::Vector3d(0, 0, kW);
    s.a_G = Eigen::Vector3d::Zero();
    traj.push(s);
  }
  return traj;
}

}  // namespace

TEST(Deskew, MatchesClosedFormOfConstantRateMotion) {
  const double t0 = 100.0, period = 0.1;
  const ImuTrajectory traj = constant_rate(t0, 20, 0.005);
  const Eigen::Matrix3d R_I_L = so3::Exp(Eigen::Vector3d(0.01, -0.02, 0.03));
  const Eigen::Vector3d p_I_L(0.1, -0.05, 0.3);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-20.0f, 20.0f), t(0.0f, static_cast<float>(period));
  std::vector<LidarPoint> pts(2000);
  for (auto& p : pts) {
    p.p_L = Eigen::Vector3f(u(rng), u(rng), u(rng));
    p.dt = t(rng);
  }
  std::vector<Eigen::Vector3f> out;
  deskew(pts, t0, t0 + period, traj, R_I_L, p_I_L, out);
  ASSERT_EQ(out.size(), pts.size());
  auto T_G_I = [](double tau) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(kW * tau, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(kV * tau, 0, 0);
    return T;
  };
  Eigen::Isometry3d T_I_L = Eigen::Isometry3d::Identity();
  T_I_L.linear() = R_I_L;
  T_I_L.translation() = p_I_L;
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d want =
        (T_I_L.inverse() * T_G_I(period).inverse() * T_G_I(pts[i].dt) * T_I_L) * pts[i].p_L.cast<double>();
    EXPECT_LT((out[i].cast<double>() - want).norm(), 1e-5) << i;
  }
}

TEST(Deskew, BufferFormEqualsValueFormForAnyThreadCount) {
  const double t0 = 5.0;
  const ImuTrajectory traj = constant_rate(t0, 20, 0.005);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-30.0f, 30.0f), t(0.0f, 0.1f);
  std::vector<LidarPoint> pts(5000);
  for (auto& p : pts) {
    p.p_L = Eigen::Vector3f(u(rng), u(rng), u(rng));
    p.dt = t(rng);
  }
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d p(0, 0, 0.3);
  const std::vector<Eigen::Vector3f> want = deskew(pts, t0, t0 + 0.1, traj, R, p);
  std::vector<Eigen::Vector3f> out(7, Eigen::Vector3f::Ones());  // a used buffer: resized and overwritten
  for (int threads : {1, 2, 3, 0}) {
    deskew(pts, t0, t0 + 0.1, traj, R, p, out, threads);
    ASSERT_EQ(out.size(), want.size());
    for (size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], want[i]) << "threads " << threads << " point " << i;
  }
  // No trajectory: points pass through unchanged.
  deskew(pts, t0, t0 + 0.1, ImuTrajectory{}, R, p, out);
  for (size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], pts[i].p_L);
}
