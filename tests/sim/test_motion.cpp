// The trajectory's analytic derivatives, the IMU and the wheel model against independent truth: finite differences
// of the poses, and strapdown integration of the noise-free IMU from the true initial state.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <iostream>

#include "liuw/sim/imu_model.hpp"
#include "liuw/sim/scenario.hpp"
#include "liuw/sim/trajectory.hpp"
#include "liuw/sim/wheel_model.hpp"

namespace liuw::sim {
namespace {

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}
Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// A drive with a turn, a grade change, bumps and speed ramps inside the first 25 s.
Scenario turning_scenario() {
  Scenario sc = default_scenario();
  sc.noise_free = true;
  sc.tunnel.segments = {{"straight", 10.0, 0, 0, 0.0, false},
                        {"arc", 0, 6.0, 60.0, 0, false},
                        {"straight", 40.0, 0, 0, 0.04, false}};
  sc.tunnel.start = Eigen::Vector3d(8.0, 0.0, 0.0);
  sc.motion.still_start = 1.0;
  sc.motion.speed = 1.0;
  sc.motion.travel = 25.0;
  sc.motion.roll_amp_deg = 1.0;
  sc.motion.pitch_amp_deg = 1.0;
  return sc;
}

TEST(SimTrajectory, DerivativesMatchFiniteDifferences) {
  const Scenario sc = turning_scenario();
  const Trajectory traj(sc);
  const double h = 1e-4;
  for (double t = 0.5; t < traj.duration(); t += 0.37) {
    const TrueState s = traj.state(t), sp = traj.state(t + h), sm = traj.state(t - h);
    EXPECT_LT((s.v_G_I - (sp.p_G_I - sm.p_G_I) / (2 * h)).norm(), 1e-6) << "t=" << t;
    EXPECT_LT((s.a_G_I - (sp.v_G_I - sm.v_G_I) / (2 * h)).norm(), 1e-4) << "t=" << t;
    const Eigen::Vector3d w_fd = log_so3(sm.R_G_I.transpose() * sp.R_G_I) / (2 * h);
    EXPECT_LT((s.w_I - w_fd).norm(), 1e-6) << "t=" << t;
    // The wheel frame obeys the non-holonomic constraint up to the bumps' tilt.
    const Eigen::Vector3d v_W = s.R_G_W.transpose() * s.v_G_W;
    EXPECT_LT(std::hypot(v_W.y(), v_W.z()), 0.05 * std::abs(v_W.x()) + 1e-9);
  }
  // It does turn, climb and stand still.
  EXPECT_NEAR(std::atan2(traj.state(traj.duration()).R_G_I(1, 0), traj.state(traj.duration()).R_G_I(0, 0)),
              M_PI / 3.0, 0.05);
  EXPECT_EQ(traj.state(0.5).v_G_I.norm(), 0.0);
}

TEST(SimTrajectory, StartsAtTheScenarioPose) {
  const Scenario sc = default_scenario();
  const Trajectory traj(sc);
  EXPECT_LT((traj.state(0.0).p_G_I - sc.motion.p_G_I).norm(), 1e-9);
  EXPECT_NEAR(traj.state(traj.duration()).u, sc.motion.travel, 1e-6);
  EXPECT_NEAR(traj.state(traj.time_at_distance(40.0)).u, 40.0, 1e-6);
}

// Trapezoidal strapdown integration from the true initial state; returns the largest position error over 20 s.
double strapdown_error(const Scenario& sc, const Trajectory& traj, const std::vector<ImuSample>& imu) {
  const Eigen::Vector3d g(0, 0, -sc.imu.gravity);
  const TrueState s0 = traj.state(0.0);
  Eigen::Matrix3d R = s0.R_G_I;
  Eigen::Vector3d v = s0.v_G_I, p = s0.p_G_I;
  double max_err = 0.0;
  for (size_t k = 0; k + 1 < imu.size() && imu[k].t - sc.t0 < 20.0; ++k) {
    const double dt = imu[k + 1].t - imu[k].t;
    const Eigen::Matrix3d R1 = R * exp_so3(0.5 * (imu[k].gyro + imu[k + 1].gyro) * dt);
    const Eigen::Vector3d a0 = R * imu[k].accel + g, a1 = R1 * imu[k + 1].accel + g;
    p += v * dt + (a0 / 3.0 + a1 / 6.0) * dt * dt;
    v += 0.5 * (a0 + a1) * dt;
    R = R1;
    max_err = std::max(max_err, (p - traj.state(imu[k + 1].t - sc.t0).p_G_I).norm());
  }
  return max_err;
}

TEST(SimImu, NoiseFreeIntegrationStaysWithinOneCentimetreOver20s) {
  Scenario sc = turning_scenario();
  const Trajectory traj(sc);
  const std::vector<ImuSample> imu = simulate_imu(sc, traj, 21.0);
  ASSERT_EQ(imu.size(), 21u * 200u);
  const double err = strapdown_error(sc, traj, imu);
  std::cout << "noise-free strapdown error over 20 s: " << err * 1000.0 << " mm\n";
  EXPECT_LT(err, 0.01);
  // The test can fail: a 1e-4 rad/s gyro bias alone gives metres.
  sc.noise_free = false;
  sc.imu.gyro_noise = sc.imu.accel_noise = sc.imu.gyro_bias_rw = sc.imu.accel_bias_rw = 0.0;
  sc.imu.gyro_bias = Eigen::Vector3d(1e-4, 0, 0);
  sc.imu.accel_bias.setZero();
  EXPECT_GT(strapdown_error(sc, traj, simulate_imu(sc, traj, 21.0)), 0.1);
}

TEST(SimImu, LevelAtRestReadsGravityOnZ) {
  Scenario sc = default_scenario();
  sc.noise_free = true;
  sc.motion.roll_amp_deg = sc.motion.pitch_amp_deg = 0.0;
  sc.wheel.extrinsic.p_I_X = Eigen::Vector3d(-0.2, 0, -0.35);
  const Trajectory traj(sc);
  const auto imu = simulate_imu(sc, traj, 1.0);
  EXPECT_LT((imu[10].accel - Eigen::Vector3d(0, 0, 9.81)).norm(), 1e-9);
  EXPECT_LT(imu[10].gyro.norm(), 1e-12);
}

TEST(SimImu, GapWindowDropsSamples) {
  Scenario sc = default_scenario();
  sc.faults.imu_gap = {{2.0, 2.5}};
  const Trajectory traj(sc);
  const auto imu = simulate_imu(sc, traj, 4.0);
  EXPECT_EQ(imu.size(), 800u - 100u);
  for (const auto& m : imu) {
    EXPECT_FALSE(m.t - sc.t0 >= 2.0 && m.t - sc.t0 < 2.5 - 1e-9);
  }
}

TEST(SimWheel, NoiseFreeSpeedEqualsTheWheelPointVelocity) {
  const Scenario sc = turning_scenario();
  const Trajectory traj(sc);
  const auto wheel = simulate_wheel(sc, traj, 20.0);
  ASSERT_EQ(wheel.size(), 1000u);
  const Eigen::Vector3d p_I_W = sc.wheel.extrinsic.p_I_X;
  const Eigen::Matrix3d R_I_W = sc.wheel.extrinsic.q_I_X.toRotationMatrix();
  const double h = 1e-4;
  double max_err = 0.0, max_speed = 0.0;
  for (const WheelSample& m : wheel) {
    const double t = m.t - sc.t0;
    // The wheel point's velocity from finite differences of the IMU poses and the lever arm.
    auto point = [&](double tt) {
      const TrueState s = traj.state(tt);
      return Eigen::Vector3d(s.p_G_I + s.R_G_I * p_I_W);
    };
    const Eigen::Vector3d v_G = (point(t + h) - point(t - h)) / (2 * h);
    const Eigen::Matrix3d R_G_W = traj.state(t).R_G_I * R_I_W;
    const double truth = (R_G_W.transpose() * v_G).x();
    max_err = std::max(max_err, std::abs(m.v_W.x() - truth));
    max_speed = std::max(max_speed, truth);
  }
  EXPECT_LT(max_err, 1e-6);
  EXPECT_GT(max_speed, 0.9);
}

TEST(SimWheel, StuckWindowReadsZeroWhileMoving) {
  Scenario sc = default_scenario();
  sc.faults.wheel_stuck = {{20.0, 25.0}};
  const Trajectory traj(sc);
  const auto wheel = simulate_wheel(sc, traj, 30.0);
  for (const auto& m : wheel) {
    const double t = m.t - sc.t0;
    if (t >= 20.0 && t < 25.0) {
      EXPECT_EQ(m.v_W.x(), 0.0);
    }
    if (t >= 15.0 && t < 20.0) {
      EXPECT_GT(m.v_W.x(), 0.2);
    }
  }
}

}  // namespace
}  // namespace liuw::sim
