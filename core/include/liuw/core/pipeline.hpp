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
#include "liuw/core/mode.hpp"
#include "liuw/core/types.hpp"

namespace liuw {

/// Everything known about one processed epoch (one row of scans.csv).
struct EpochResult {
  double t = 0.0;                  ///< epoch time = scan end time
  Mode mode = Mode::kInit;
  bool has_lidar = true;           ///< false for blackout epochs (UWB / wheel / IMU only)
  Eigen::Vector3d p_G_I = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_G_I = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_G_I = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 1> pose_cov_diag = Eigen::Matrix<double, 6, 1>::Zero();  ///< [rot(3), pos(3)]
  double sigma_p_max = 0.0, sigma_r_max = 0.0;   ///< eq. (16) normalised max eigenvalues
  Eigen::Vector3d degenerate_dir_p = Eigen::Vector3d::Zero();  ///< eigenvector of sigma_p_max
  bool degenerate = false;
  size_t points_in = 0, points_used = 0, matched = 0;
  int iterations = 0;
  bool converged = false;
  int uwb_ranges_used = 0, uwb_ranges_rejected = 0;
  int uwb_positions_used = 0, uwb_positions_rejected = 0;
  int wheel_used = 0;
  double wheel_scale = 1.0;
  double ms_preprocess = 0.0, ms_update = 0.0, ms_map = 0.0, ms_total = 0.0;
  std::string event;               ///< e.g. "init", "imu_gap", "reinit", "lidar_blackout"
};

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
  // samples are dropped and counted). Processing happens inside feed_* as soon as an epoch is complete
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
  };
  Counters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace liuw
