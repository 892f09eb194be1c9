// The LiDAR's part of an epoch (section V-C, eq. 14): preprocessing (stride, range, voxel filter), deskew by
// backward propagation to the scan end t_k, the point-to-plane model against the local map (with, in LIW, the
// LiDAR's translation information along the degenerate direction removed), and the map insertion rule.
#pragma once

#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/degeneracy.hpp"
#include "liuw/core/filter_state.hpp"
#include "liuw/core/deskew.hpp"
#include "liuw/core/ieskf.hpp"
#include "liuw/core/lidar_model.hpp"
#include "liuw/core/mode.hpp"
#include "liuw/core/voxel_map.hpp"

namespace liuw {

/// map.drift_scan's shape [m^2 per unit of drift_scan and metre]: along each eigenvector of the scan's position
/// information A_p (G, 1/m^2; the position block, rotation held) sigma^4 / threshold_p^2, with sigma^2 = 1 / lambda
/// capped at threshold_p^2 (read as metres, as with B + sqrt), so that it falls with the square of the variance where
/// the LiDAR is strong; none along
/// `projected` (LIW's projected direction, unit or zero: the wheel holds it, not the LiDAR).
Eigen::Matrix3d weak_axis_drift(const Eigen::Matrix3d& A_p, double threshold_p, const Eigen::Vector3d& projected);

class LidarUpdater {
 public:
  /// `config` must outlive the updater.
  explicit LidarUpdater(const Config& config);
  /// Preprocesses and deskews `scan` to t_k with the epoch's IMU trajectory and adds the point-to-plane model to
  /// `models` (not for the first scan: the map is empty). Returns the number of points kept by preprocessing.
  size_t collect(const LidarScan& scan, double t_k, const ImuTrajectory& traj, const State& x, Mode mode,
                 const DegeneracyResult& degeneracy, std::vector<MeasurementModel*>& models);
  /// Planes matched by the model in `update` (0 when the model did not run).
  size_t matched(const UpdateResult& update, const std::vector<MeasurementModel*>& models) const;
  /// Moves the map anchor's reference to the robot's prior position at t_k and adds the map's drift (map.drift_rot
  /// on roll and pitch, map.drift_yaw on yaw, map.drift_pos, and map.drift_scan along the axes the last scan
  /// constrained weakly, per metre travelled since the last epoch) to its covariance: the map built from the scans
  /// inherits their registration errors.
  void advance_anchor(FilterState& prior, bool building_map) const;
  /// The pose covariance relative to the map, [dtheta (body), dp (G)], that the prior and the last linearisation's
  /// LiDAR information (before LIW's projection) give: degeneracy's "scan" covariance (eq. 15-17).
  Eigen::Matrix<double, 6, 6> scan_covariance(const FilterState& prior) const;
  /// The scan's translation information (before LIW's projection) in G [1/m^2]: R_G_M A_pp R_G_M^T of the last
  /// linearisation; zero when the scan was not registered (the first scan, too few matches).
  Eigen::Matrix3d position_information_G(const State& x) const;
  /// The pose covariance [dtheta (body), dp_G] of this scan's LiDAR information alone, (A + eps I)^-1 with eps a
  /// prior of 1 km / 1000 rad (so that a scan without information reads as that): degeneracy's "information".
  Eigen::Matrix<double, 6, 6> information_covariance(const State& x) const;
  /// Degeneracy (eq. 15-17) of the epoch on the covariance degeneracy.covariance names (the posterior's, this scan's
  /// information alone, or the prior's with this scan); an epoch without a scan is degenerate (`last`'s measure).
  DegeneracyResult degeneracy(const FilterState& posterior, const FilterState& prior, bool has_scan,
                              const DegeneracyResult& last) const;
  /// Puts the scan into G with the posterior pose and inserts it into the map when it was registered (at least
  /// lidar.min_matches planes) or is the first scan; every 10th scan drops voxels beyond map.local_radius.
  void insert(const State& x, size_t matched);
  /// The last scan in G (deskewed, downsampled).
  const std::vector<Eigen::Vector3f>& last_scan_G() const { return last_scan_G_; }
  const VoxelMap& map() const { return map_; }
  /// The local map's points in G (the map is stored in M; T_G_M is the anchor of x).
  std::vector<Eigen::Vector3f> map_points_G(const State& x) const;
  const LidarModel& model() const { return model_; }

 private:
  /// The last linearisation's LiDAR information in [dtheta (body), dp_G] (zero when the scan was not registered).
  Eigen::Matrix<double, 6, 6> information_G(const State& x) const;
  const Config& cfg_;
  VoxelMap map_;
  LidarModel model_;
  bool first_scan_ = true;
  bool registering_ = false;  // the last collected scan was registered (not the first)
  Eigen::Vector3d projected_{Eigen::Vector3d::Zero()};  // LIW's projected direction of the last scan (0: none)
  long scans_ = 0;
  std::vector<LidarPoint> kept_;  ///< the preprocessed scan (reused buffer)
  std::vector<Eigen::Vector3f> last_scan_G_, scan_M_;  ///< the last scan in G (outputs) and in M (map insertion)
};

}  // namespace liuw
