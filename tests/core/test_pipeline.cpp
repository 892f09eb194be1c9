// The pipeline's time handling without a map: a stationary IMU-only stream initialises the filter, runs
// blackout epochs (no LiDAR) that keep the robot where it is, counts dropped inputs, and the divergence guard
// re-initialises from the last good state when an IMU spike makes the state invalid.
#include <gtest/gtest.h>

#include <vector>

#include "liuw/core/pipeline.hpp"

using namespace liuw;

namespace {

Config stationary_config() {
  Config c;
  c.uwb.enabled = false;
  c.wheel.enabled = false;
  c.init.p_G_I = Eigen::Vector3d(11.49, -0.019, 0.971);
  return c;
}

ImuSample level(double t) {
  ImuSample s;
  s.t = t;
  s.accel = Eigen::Vector3d(0.0, 0.0, 9.81);
  return s;
}

}  // namespace

TEST(Pipeline, StationaryImuOnlyRunsBlackoutEpochsAndStaysPut) {
  Pipeline pipe(stationary_config());
  std::vector<EpochResult> out;
  pipe.on_epoch = [&](const EpochResult& r) { out.push_back(r); };
  for (int i = 0; i <= 1000; ++i) pipe.feed_imu(level(100.0 + 0.005 * i));  // 5 s at 200 Hz
  pipe.finish();
  ASSERT_TRUE(pipe.initialized());
  // Initialised after 1 s; then an epoch every max_lidar_gap (0.3 s) of IMU: about 13 in the last 4 s.
  ASSERT_GE(out.size(), 12u);
  ASSERT_LE(out.size(), 14u);
  for (const auto& r : out) {
    EXPECT_FALSE(r.has_lidar);
    EXPECT_NE(r.event.find("lidar_blackout"), std::string::npos);
    EXPECT_LT((r.p_G_I - Eigen::Vector3d(11.49, -0.019, 0.971)).norm(), 1e-6);
    EXPECT_LT(r.v_G_I.norm(), 1e-6);
  }
  for (size_t i = 1; i < out.size(); ++i) EXPECT_NEAR(out[i].t - out[i - 1].t, 0.3, 1e-9);
  // Without any aiding the position covariance grows (IMU random walk).
  EXPECT_GT(out.back().pose_cov(3, 3), out.front().pose_cov(3, 3));
}

TEST(Pipeline, DropsAndCountsBadImuSamples) {
  Pipeline pipe(stationary_config());
  pipe.feed_imu(level(1.0));
  pipe.feed_imu(level(1.0));   // duplicated stamp
  pipe.feed_imu(level(0.9));   // backwards
  ImuSample nan = level(1.1);
  nan.gyro.x() = std::numeric_limits<double>::quiet_NaN();
  pipe.feed_imu(nan);          // NaN
  pipe.feed_imu(level(1.2));
  EXPECT_EQ(pipe.counters().imu_dropped, 3u);
  LidarScan early;             // a scan before initialisation cannot be used
  early.t_start = 1.1;
  early.t_end = 1.2;
  pipe.feed_scan(early);
  EXPECT_EQ(pipe.counters().scans_dropped, 1u);
}

TEST(Pipeline, DivergenceGuardReinitialisesFromLastGoodState) {
  Pipeline pipe(stationary_config());
  std::vector<EpochResult> out;
  pipe.on_epoch = [&](const EpochResult& r) { out.push_back(r); };
  for (int i = 0; i <= 600; ++i) {
    ImuSample s = level(0.005 * i);
    if (i == 450) s.accel = Eigen::Vector3d(2e4, 0.0, 9.81);  // a saturated, absurd spike: 50 m/s in 5 ms
    pipe.feed_imu(s);
  }
  pipe.finish();
  bool reinit = false;
  for (const auto& r : out) {
    EXPECT_TRUE(r.p_G_I.allFinite());
    if (r.event.find("reinit") != std::string::npos) {
      reinit = true;
      EXPECT_LT(r.v_G_I.norm(), 1e-6);  // restarted at rest from the last good state
    }
  }
  EXPECT_TRUE(reinit) << "a state with |v| > 50 m/s must be caught";
  EXPECT_LT((out.back().p_G_I - Eigen::Vector3d(11.49, -0.019, 0.971)).norm(), 0.5);
}
