// The pipeline orders measurements in time and runs one update epoch per LiDAR scan (or, during a LiDAR
// blackout, per max_lidar_gap of UWB/wheel data): IMU propagation (eq. 1), deskew, the iterated update of
// eq. (4) with the LiDAR, UWB and wheel models the current mode allows, degeneracy detection (eq. 15-17) and
// the mode switch (eq. 18-19). The same API serves `liuw run`, the ROS node and the simulator's tests.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/epoch_result.hpp"
#include "liuw/core/mode.hpp"
#include "liuw/core/types.hpp"

namespace liuw {

/// Logger hook: the library never prints.
enum class LogLevel { kDebug, kInfo, kWarn, kError };
using LogFn = std::function<void(LogLevel, const std::string&)>;

class Pipeline {
 public:
  explicit Pipeline(const Config& config);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // Feeding: any order across sensors; each sensor's own stream should be time-ordered (late or duplicated
  // samples are dropped and counted; a clock that jumps back by more than pipeline.clock_jump is re-based, see
  // clock_guard.hpp). feed_imu throws ImuUnitsError when the accelerometer at rest is implausible for imu.gravity. Processing happens inside feed_* as soon as an epoch is complete
  // (the IMU has passed its end time); results are delivered through the callback.
  void feed_imu(const ImuSample& sample);
  void feed_scan(LidarScan scan);
  void feed_wheel(const WheelSample& sample);
  void feed_uwb_range(const UwbRange& range);
  void feed_uwb_position(const UwbPosition& position);
  /// End of data: processes what can still be processed.
  void finish();

  std::function<void(const EpochResult&)> on_epoch;
  /// The deskewed, downsampled scan of the last epoch in G (for the node and the map output).
  const std::vector<Eigen::Vector3f>& last_scan_G() const;
  /// Points of the current local map (copy; for visualisation).
  std::vector<Eigen::Vector3f> local_map_points() const;
  void set_logger(LogFn logger);

  bool initialized() const;
  Mode mode() const;
  /// Stamp of the first message fed (NaN before any): log messages give times relative to it.
  double t_origin() const;
  /// Counters of dropped / late / duplicated inputs, by reason.
  struct Counters {
    size_t imu_dropped = 0, scans_dropped = 0, wheel_dropped = 0, uwb_dropped = 0;
    size_t clock_jumps = 0;  ///< clock jumps back found and re-based (pipeline.clock_jump)
  };
  Counters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace liuw
