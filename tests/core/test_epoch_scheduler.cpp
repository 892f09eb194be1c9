// EpochScheduler: a scan epoch only once the IMU has passed the scan end, late and out-of-order scans dropped,
// blackout epochs every max_lidar_gap of IMU when no scan is waiting.
#include <gtest/gtest.h>

#include "liuw/core/epoch_scheduler.hpp"

using namespace liuw;

namespace {
LidarScan scan(double t0, double t1) {
  LidarScan s;
  s.t_start = t0;
  s.t_end = t1;
  return s;
}
}  // namespace

TEST(EpochScheduler, WaitsForTheImuThenRunsTheScan) {
  PipelineConfig cfg;
  EpochScheduler sch(cfg);
  size_t late = 0;
  sch.imu_reached(10.05);
  ASSERT_TRUE(sch.add(scan(10.0, 10.1)));
  EXPECT_FALSE(sch.next(10.0, late)) << "the IMU has not reached the scan end";
  sch.imu_reached(10.1);
  const auto e = sch.next(10.0, late);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->t_k, 10.1);
  ASSERT_TRUE(e->scan);
  EXPECT_EQ(e->scan->t_start, 10.0);
  EXPECT_EQ(late, 0u);
}

TEST(EpochScheduler, DropsOutOfOrderAndLateScans) {
  PipelineConfig cfg;
  EpochScheduler sch(cfg);
  EXPECT_TRUE(sch.add(scan(10.0, 10.1)));
  EXPECT_FALSE(sch.add(scan(9.9, 10.0))) << "ends before the previous scan";
  EXPECT_FALSE(sch.add(scan(10.2, 10.1))) << "ends before it starts";
  EXPECT_TRUE(sch.add(scan(10.1, 10.2)));
  sch.imu_reached(11.0);
  size_t late = 0;
  const auto e = sch.next(10.15, late);  // the last epoch was after the first scan's end
  EXPECT_EQ(late, 1u);
  ASSERT_TRUE(e && e->scan);
  EXPECT_EQ(e->t_k, 10.2);
}

TEST(EpochScheduler, BlackoutEpochsEveryMaxLidarGap) {
  PipelineConfig cfg;
  cfg.max_lidar_gap = 0.3;
  EpochScheduler sch(cfg);
  size_t late = 0;
  sch.imu_reached(5.25);
  EXPECT_FALSE(sch.next(5.0, late));
  sch.imu_reached(5.31);
  const auto e = sch.next(5.0, late);
  ASSERT_TRUE(e);
  EXPECT_FALSE(e->scan);
  EXPECT_DOUBLE_EQ(e->t_k, 5.3);
  EXPECT_TRUE(sch.add(scan(5.3, 5.4)));
  EXPECT_EQ(sch.drop_all(), 1u);
}
