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
#include <optional>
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
  std::optional<double> bias;  ///< the anchor's range bias (absent: uwb.range_bias)
};

struct UwbPositionMeas {
  Eigen::Vector3d p_G_U;
  RelativePose rel;
};

/// eq. (9) compensated: p_G_U = R_G_I (dR p_I_U + dp) + p_G_I; Jacobian w.r.t. [dtheta_G_I, dp_G_I, dp_I_U].
Eigen::Vector3d tag_position(const State& x, const RelativePose& rel, Eigen::Matrix<double, 3, 9>* H);
/// eq. (8): predicted range and its Jacobian (1 x 9 over [dtheta_G_I, dp_G_I, dp_I_U]).
double predicted_range(const State& x, const UwbRangeMeas& m, Eigen::Matrix<double, 1, 9>* H);

/// Per-anchor ranges, eq. (7)-(9), with the chi-square gate (NLOS) at the first iteration.
class UwbRangeModel : public MeasurementModel {
 public:
  /// `gate` false: no chi-square gate (ranges already checked, uwb_reentry.hpp).
  UwbRangeModel(const UwbConfig& config, bool estimate_lever_arm, std::vector<UwbRangeMeas> ranges, bool gate = true);
  RowCounts linearize(const State& x, const LinearizeContext& ctx, NormalEquations& ne) override;
  bool empty() const { return ranges_.empty(); }

 private:
  const UwbConfig& cfg_;
  bool estimate_lever_arm_;
  std::vector<UwbRangeMeas> ranges_;
  bool gate_on_;
  std::vector<char> ok_;
  RowCounts gate_;  // decided at the first iteration, kept for the later ones
};

/// Tag positions in G, eq. (5)-(6), with the chi-square gate at the first iteration.
class UwbPositionModel : public MeasurementModel {
 public:
  UwbPositionModel(const UwbConfig& config, bool estimate_lever_arm, std::vector<UwbPositionMeas> positions);
  RowCounts linearize(const State& x, const LinearizeContext& ctx, NormalEquations& ne) override;
  bool empty() const { return positions_.empty(); }

 private:
  const UwbConfig& cfg_;
  bool estimate_lever_arm_;
  std::vector<UwbPositionMeas> positions_;
  std::vector<char> ok_;
  RowCounts gate_;
};

}  // namespace liuw
