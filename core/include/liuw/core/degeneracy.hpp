// Degeneracy detection from the pose covariance, eq. (15)-(17).
// B = the 6x6 rotation/translation block of P; M = B^T B (or B, config); eigen-decomposition of M_rr and M_pp;
// sigma = normalised eigenvalues ("sqrt": sqrt(eig), which for M = B^T B is back in covariance units;
// "none": raw; "trace" (default): sqrt(eig) / sum sqrt(eig), the share of the largest axis in the total
// uncertainty, in [1/3, 1]); degenerate when sigma_max reaches D_p and/or D_r (config "combine").
// Why "trace" by default: point-to-plane normals fitted to noisy points carry a little spurious information
// along a featureless tunnel, so the absolute variance there stays small (overconfident) while its share
// of the total grows from ~0.45 in a structured roadway to ~0.95 in a plain one (docs/config.md).
#pragma once

#include <Eigen/Core>

#include "liuw/core/config.hpp"
#include "liuw/core/config.hpp"

namespace liuw {

struct DegeneracyResult {
  Eigen::Vector3d sigma_p = Eigen::Vector3d::Zero();  ///< descending
  Eigen::Vector3d sigma_r = Eigen::Vector3d::Zero();  ///< descending
  Eigen::Matrix3d V_p = Eigen::Matrix3d::Identity();  ///< eigenvectors (columns, matching sigma_p)
  Eigen::Matrix3d V_r = Eigen::Matrix3d::Identity();
  bool degenerate_p = false, degenerate_r = false;
  bool degenerate = false;  ///< combined per config
  double sigma_p_max() const { return sigma_p(0); }
  double sigma_r_max() const { return sigma_r(0); }
};

/// eq. (15)-(17) on a 6x6 pose covariance B = [rotation (body), position (G)].
DegeneracyResult detect_degeneracy(const Eigen::Matrix<double, 6, 6>& B, const DegeneracyConfig& config);
/// No LiDAR (a blackout): nothing constrains the motion but the IMU, so the epoch counts as degenerate (sigma_max 1)
/// along the last known direction, and the wheel is used.
DegeneracyResult degenerate_without_lidar(const DegeneracyResult& last);

}  // namespace liuw
