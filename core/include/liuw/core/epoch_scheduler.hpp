// Which epoch comes next: one per LiDAR scan as soon as the IMU has passed the scan's end (so that the scan can be
// deskewed and the state propagated to it), or, during a LiDAR blackout, one per pipeline.max_lidar_gap of IMU data
// (UWB / wheel / IMU only). Scans that end before the last epoch are late and dropped.
#pragma once

#include <optional>

#include "liuw/core/config.hpp"
#include "liuw/core/timed_buffer.hpp"
#include "liuw/core/types.hpp"

namespace liuw {

class EpochScheduler {
 public:
  /// `config` must outlive the scheduler.
  explicit EpochScheduler(const PipelineConfig& config) : cfg_(config) {}
  /// The IMU has reached t (stamps in order): data up to t can be processed.
  void imu_reached(double t) { imu_t_ = t; }
  double imu_time() const { return imu_t_; }
  /// Buffers a scan; false (dropped) when its end is not finite, before its start, or not after the previous
  /// scan's end.
  bool add(LidarScan scan);

  struct Epoch {
    double t_k = 0.0;
    std::optional<LidarScan> scan;  ///< empty for a blackout epoch
  };
  /// The next epoch after the last one at t_prev, or nothing while the IMU has not passed it. `late` counts the
  /// scans dropped because they end at or before t_prev.
  std::optional<Epoch> next(double t_prev, size_t& late);
  /// Drops scans ending before t (a bounded buffer while the IMU is missing); returns how many.
  size_t drop_before(double t) { return scans_.prune_before(t); }
  /// Drops the buffered scans (at the end of the data: the IMU never reached their end); returns how many.
  size_t drop_all();

 private:
  const PipelineConfig& cfg_;
  TimedBuffer<LidarScan> scans_;
  double imu_t_ = -1e300, last_scan_t_ = -1e300;
};

}  // namespace liuw
