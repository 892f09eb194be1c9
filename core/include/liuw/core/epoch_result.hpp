// What one processed epoch reports (one row of scans.csv), and how the pipeline's parts fill it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <string>

#include "liuw/core/degeneracy.hpp"
#include "liuw/core/filter_state.hpp"
#include "liuw/core/mode.hpp"
#include "liuw/core/types.hpp"
#include "liuw/core/wheel_slip.hpp"

namespace liuw {

/// Everything known about one processed epoch (one row of scans.csv).
struct EpochResult {
  double t = 0.0;                  ///< epoch time = scan end time
  Mode mode = Mode::kInit;
  bool has_lidar = true;           ///< false for blackout epochs (UWB / wheel / IMU only)
  Eigen::Vector3d p_G_I = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_G_I = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_G_I = Eigen::Vector3d::Zero();
  /// Pose covariance [rotation (body, right perturbation), position (G)], the 6x6 block of P.
  Eigen::Matrix<double, 6, 6> pose_cov = Eigen::Matrix<double, 6, 6>::Zero();
  /// The scan's LiDAR translation information in G before LIW's projection [1/m^2] (zero without a registered
  /// scan): its value along the roadway is what degeneracy detection should follow.
  Eigen::Matrix3d lidar_info_p_G = Eigen::Matrix3d::Zero();
  double sigma_p_max = 0.0, sigma_r_max = 0.0;   ///< eq. (16) normalised max eigenvalues
  Eigen::Vector3d degenerate_dir_p = Eigen::Vector3d::Zero();  ///< eigenvector of sigma_p_max
  bool degenerate = false;
  size_t points_in = 0, points_used = 0, matched = 0;
  int iterations = 0;
  bool converged = false;
  int uwb_ranges_used = 0, uwb_ranges_rejected = 0;
  int uwb_positions_used = 0, uwb_positions_rejected = 0;
  int uwb_zone = 0;                ///< the 1-based UWB zone the epoch's mode was chosen in (0: outside every zone)
  /// false while the heading in G is not known: UWB anchors give G, but neither init.yaw_deg nor anything since
  bool heading_known = true;
  int wheel_used = 0;
  double wheel_scale = 1.0;
  WheelHealth wheel_health = WheelHealth::kOk;  ///< the slip detector's verdict (wheel_slip.hpp)
  /// Mean NIS of the epoch's wheel NHC rows against the prior (2 dof; WheelUpdater::nhc_nis), NaN without samples.
  double wheel_nhc_nis = std::numeric_limits<double>::quiet_NaN();
  double ms_preprocess = 0.0, ms_update = 0.0, ms_map = 0.0, ms_total = 0.0;
  std::string event;               ///< e.g. "init", "imu_gap", "reinit", "lidar_blackout"
};

/// Appends `event` to a ';'-separated event list.
void add_event(std::string& events, const char* event);
/// The row of an epoch at t_k as it starts: its time, the scan's size (no scan: the event "lidar_blackout"), and the
/// events noted since the last epoch.
EpochResult start_epoch_result(double t_k, const LidarScan* scan, std::string events);

/// The posterior's part of the row: pose, velocity, pose covariance, degeneracy (eq. 15-17), wheel scale.
void record_posterior(const FilterState& belief, const DegeneracyResult& degeneracy, double wheel_scale,
                      EpochResult& result);

}  // namespace liuw
