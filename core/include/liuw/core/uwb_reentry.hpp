// Re-entering a UWB zone after a drive outside (beyond the paper; issue 13): the first ranges of the zone arrive
// against a prediction that may be metres off, so the chi-square gate of eq. (9), which divides by the filter's
// covariance, may reject them all, while a lone NLOS range that passes it pulls the state. So the ranges of the
// first uwb.reentry_window seconds after entering LIU are held back and checked jointly: every range is compared with
// the predicted tag track shifted by one common offset dp (the drift is common to the seconds of the window),
//   r_i - b_i = | q_i + dp - p_G_a(i) | + n_i,    q_i = R_G_I(t_i) p_I_U + p_G_I(t_i) (the predicted tag),
// and dp is found by RANSAC over triples of ranges from three different anchors (Gauss-Newton from dp = 0, the
// prediction, with the prior dp ~ N(0, P_p): from along the roadway the anchors pin the along-axis offset but
// hardly the lateral and vertical ones, which the filter knows to centimetres), refined on the largest
// consistent set (|residual| <= reentry_gate * range_std). Only that set enters
// the filter (the held ranges, compensated to t_k with the predicted track, without the chi-square gate, since
// they were checked); the others are counted as rejected (uwb_updater.hpp).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace liuw {

/// One held range: the anchor, the range with its bias removed, and the predicted tag position at its time.
struct ReentryRange {
  Eigen::Vector3d p_G_anchor = Eigen::Vector3d::Zero();
  double range = 0.0;                        ///< measured range minus the anchor's bias [m]
  Eigen::Vector3d q_G = Eigen::Vector3d::Zero();  ///< predicted tag position in G at the range's time [m]
  int anchor_id = 0;
};

struct ReentryResult {
  bool ok = false;            ///< a consistent set as ReentryCriteria asks
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< dp: the predicted track's error [m]
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();     ///< its covariance from the consistent set and the prior [m^2]
  std::vector<char> inlier;   ///< per range
  int inliers = 0, anchors = 0;
};

/// What the check asks of a consistent set.
struct ReentryCriteria {
  double range_std = 0.05;   ///< [m]
  double gate_sigmas = 3.0;  ///< a range is consistent within gate_sigmas * range_std
  int min_ranges = 6;        ///< ranges in the set at least (from >= 3 anchors) ...
  double min_share = 0.75;   ///< ... and this share of all
};

/// The joint check above: `P_p` the prior covariance of the predicted position [m^2] (positive definite). The
/// prediction itself (dp = 0) is the first hypothesis; another offset must explain more ranges to replace it.
ReentryResult check_reentry(const std::vector<ReentryRange>& ranges, const Eigen::Matrix3d& P_p,
                            const ReentryCriteria& criteria);

}  // namespace liuw
