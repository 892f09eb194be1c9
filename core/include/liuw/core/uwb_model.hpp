// UWB residuals: the tag position, eq. (5)-(6), and per-anchor ranges, eq. (7)-(9).
//
// Timing: a UWB measurement taken at t_u inside the epoch (t_{k-1}, t_k] is compensated to the update time t_k
// with the IMU motion, exactly as the LiDAR points are deskewed: T_G_I(t_u) = T_G_I(t_k) dT_u, where
// dT_u = T_G_I(t_k)^{-1} T_G_I(t_u) comes from the forward propagation and is held fixed. So
//   p_G_U(t_u) = R_G_I (dR_u p_I_U + dp_u) + p_G_I      (eq. 9 at t_u)
// and every measurement joins the single MAP problem of eq. (4) at t_k (no extra propagate/update cycles).
// Outliers (NLOS) are rejected at the first iteration by a chi-square test on the Mahalanobis distance of the
// innovation with S = H P H^T + R.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/ieskf.hpp"

namespace liuw {

/// A measurement's motion relative to the update time: T_G_I(t) = T_G_I(t_k) * (dR, dp).
struct RelativePose {
  Eigen::Matrix3d dR = Eigen::Matrix3d::Identity();
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
};

struct UwbRangeMeas {
  Eigen::Vector3d p_G_anchor;
  double range = 0.0;
  RelativePose rel;
};

struct UwbPositionMeas {
  Eigen::Vector3d p_G_U;
  RelativePose rel;
};

/// eq. (9) compensated: p_G_U = R_G_I (dR p_I_U + dp) + p_G_I; Jacobian w.r.t. [dtheta_G_I, dp_G_I, dp_I_U].
Eigen::Vector3d tag_position(const State& x, const RelativePose& rel, Eigen::Matrix<double, 3, 9>* H);
/// eq. (8): predicted range and its Jacobian (1 x 9 over [dtheta_G_I, dp_G_I, dp_I_U]).
double predicted_range(const State& x, const UwbRangeMeas& m, Eigen::Matrix<double, 1, 9>* H);

class UwbModel : public MeasurementModel {
 public:
  explicit UwbModel(const UwbConfig& config, bool estimate_lever_arm);
  void set(std::vector<UwbRangeMeas> ranges, std::vector<UwbPositionMeas> positions);
  void linearize(const State& x, const LinearizeContext& ctx, NormalEquations& ne) override;
  int ranges_used() const { return ranges_used_; }
  int ranges_rejected() const { return ranges_rejected_; }
  int positions_used() const { return positions_used_; }
  int positions_rejected() const { return positions_rejected_; }

 private:
  UwbConfig cfg_;
  bool estimate_lever_arm_;
  std::vector<UwbRangeMeas> ranges_;
  std::vector<UwbPositionMeas> positions_;
  std::vector<char> range_ok_, position_ok_;
  int ranges_used_ = 0, ranges_rejected_ = 0, positions_used_ = 0, positions_rejected_ = 0;
};

}  // namespace liuw
