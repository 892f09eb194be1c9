// core/deskew: backward propagation against closed-form poses. A robot turning at a constant rate while
// accelerating observes fixed world points during one sweep; each point moved to the sweep end must equal the
// point seen from the end pose, and ImuTrajectory's poses must equal the closed-form ones.
#include <gtest/gtest.h>

#include <random>

#include "liuw/core/deskew.hpp"
#include "liuw/core/so3.hpp"

using namespace liuw;

namespace {

struct Motion {
  Eigen::Matrix3d R0 = so3::Exp(Eigen::Vector3d(0.05, -0.02, 0.7));
  Eigen::Vector3d p0{3.0, -1.0, 0.5};
  Eigen::Vector3d v0{0.8, 0.3, -0.05};
  Eigen::Vector3d omega{0.05, -0.1, 0.6};  // body rate [rad/s]
  Eigen::Vector3d a_G{0.4, -0.2, 0.05};    // acceleration in G [m/s^2]
  Eigen::Matrix3d R(double t) const { return R0 * so3::Exp(omega * t); }
  Eigen::Vector3d p(double t) const { return p0 + v0 * t + 0.5 * a_G * t * t; }
  Eigen::Vector3d v(double t) const { return v0 + a_G * t; }
};

/// The recorded IMU steps of [0, t_end] every 5 ms, as the integrator records them.
ImuTrajectory record(const Motion& m, double t_end) {
  ImuTrajectory traj;
  for (double t = 0.0; t <= t_end + 1e-12; t += 0.005) {
    TrajectorySample s;
    s.t = t;
    s.R_G_I = m.R(t);
    s.p_G_I = m.p(t);
    s.v_G_I = m.v(t);
    s.omega_I = m.omega;
    s.a_G = m.a_G;
    traj.push(s);
  }
  return traj;
}

}  // namespace

TEST(Deskew, TrajectoryInterpolatesTheClosedFormPoses) {
  const Motion m;
  const ImuTrajectory traj = record(m, 0.1);
  for (double t : {0.0, 0.0123, 0.05, 0.0999, 0.1}) {
    Eigen::Matrix3d R;
    Eigen::Vector3d p, v;
    traj.at(t, R, p, v);
    EXPECT_LT(so3::Log(m.R(t).transpose() * R).norm(), 1e-12) << t;
    EXPECT_LT((p - m.p(t)).norm(), 1e-12) << t;
    EXPECT_LT((v - m.v(t)).norm(), 1e-12) << t;
  }
  Eigen::Matrix3d dR;
  Eigen::Vector3d dp, dv;
  traj.relative(0.1, 0.03, dR, dp, dv);
  EXPECT_LT(so3::Log((m.R(0.1).transpose() * m.R(0.03)).transpose() * dR).norm(), 1e-12);
  EXPECT_LT((dp - m.R(0.1).transpose() * (m.p(0.03) - m.p(0.1))).norm(), 1e-12);
  EXPECT_LT((dv - (m.v(0.03) - m.v(0.1))).norm(), 1e-12);
}

TEST(Deskew, PointsMovedToTheSweepEndMatchTheEndPose) {
  const Motion m;
  const double t_start = 0.0, t_end = 0.1;
  const ImuTrajectory traj = record(m, t_end);
  const Eigen::Matrix3d R_I_L = so3::Exp(Eigen::Vector3d(0.01, -0.02, 0.03));
  const Eigen::Vector3d p_I_L(0.1, 0.0, 0.3);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-10.0, 10.0), ut(0.0, 0.1);
  std::vector<LidarPoint> points;
  std::vector<Eigen::Vector3d> world;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d X(u(rng), u(rng), 0.5 * u(rng));
    const double t = ut(rng);
    const Eigen::Matrix3d R_G_L = m.R(t) * R_I_L;
    const Eigen::Vector3d p_G_L = m.R(t) * p_I_L + m.p(t);
    LidarPoint pt;
    pt.p_L = (R_G_L.transpose() * (X - p_G_L)).cast<float>();
    pt.dt = static_cast<float>(t - t_start);
    points.push_back(pt);
    world.push_back(X);
  }
  const std::vector<Eigen::Vector3f> out = deskew(points, t_start, t_end, traj, R_I_L, p_I_L);
  ASSERT_EQ(out.size(), points.size());
  const Eigen::Matrix3d R_G_Lend = m.R(t_end) * R_I_L;
  const Eigen::Vector3d p_G_Lend = m.R(t_end) * p_I_L + m.p(t_end);
  double worst = 0.0, moved = 0.0;
  for (size_t i = 0; i < out.size(); ++i) {
    const Eigen::Vector3d expected = R_G_Lend.transpose() * (world[i] - p_G_Lend);
    worst = std::max(worst, (out[i].cast<double>() - expected).norm());
    moved = std::max(moved, (points[i].p_L.cast<double>() - expected).norm());
  }
  EXPECT_LT(worst, 1e-5) << "float precision of the points is the only error";
  EXPECT_GT(moved, 0.05) << "the sweep's motion must matter, or the test proves nothing";
}

TEST(Deskew, EmptyTrajectoryLeavesPointsAsTheyAre) {
  std::vector<LidarPoint> points(3);
  points[1].p_L = Eigen::Vector3f(1, 2, 3);
  const auto out = deskew(points, 0.0, 0.1, ImuTrajectory{}, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  EXPECT_EQ(out[1], Eigen::Vector3f(1, 2, 3));
}

TEST(Deskew, BufferFormEqualsValueFormForAnyThreadCount) {
  const Motion m;
  const ImuTrajectory traj = record(m, 0.1);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-30.0f, 30.0f), t(0.0f, 0.1f);
  std::vector<LidarPoint> pts(5000);
  for (auto& p : pts) {
    p.p_L = Eigen::Vector3f(u(rng), u(rng), u(rng));
    p.dt = t(rng);
  }
  const Eigen::Matrix3d R_I_L = so3::Exp(Eigen::Vector3d(0.01, -0.02, 0.03));
  const Eigen::Vector3d p_I_L(0.1, 0.0, 0.3);
  const std::vector<Eigen::Vector3f> want = deskew(pts, 0.0, 0.1, traj, R_I_L, p_I_L);
  std::vector<Eigen::Vector3f> out(7, Eigen::Vector3f::Ones());  // a used buffer: resized and overwritten
  for (int threads : {1, 2, 3, 0}) {
    deskew(pts, 0.0, 0.1, traj, R_I_L, p_I_L, out, threads);
    ASSERT_EQ(out.size(), want.size());
    for (size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], want[i]) << "threads " << threads << " point " << i;
  }
}
