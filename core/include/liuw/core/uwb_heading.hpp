// The heading of a start without a survey (beyond the paper; issue 13): the UWB anchors give the mine frame G, but
// with neither init.p_G_I nor init.yaw_deg the filter starts at heading 0. Once the start is located (the ranges at
// standstill, uwb_reentry.hpp), the ranges of the first init.heading_distance metres of motion are held and the
// LiDAR-inertial track is fitted to them by a rotation psi about the vertical through the located start p0 and a
// translation t:
//   r_i - b_i = | p0 + Rz(psi) (q_i - p0) + t - p_G_a(i) | + n_i,     q_i the predicted tag position at t_i,
// psi from a grid (every 2 deg: the residuals are far from linear in psi) refined with t by Gauss-Newton, and the
// consistent set (|residual| <= gate) as in the re-entry check, and psi's std below 1 deg (standing still, or a
// track seen end-on, leaves it open). The pipeline then turns the state and the map anchor by Rz(psi) about p0 and
// moves them by t (pipeline.cpp).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "liuw/core/uwb_reentry.hpp"

namespace liuw {

struct HeadingResult {
  bool ok = false;
  double psi = 0.0;       ///< the track's heading error: truth = Rz(psi) (track - p0) + p0 + t [rad]
  double psi_std = 0.0;   ///< [rad]
  Eigen::Vector3d t = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();  ///< of (psi, t)
  int inliers = 0, anchors = 0;
};

/// The fit above over `ranges` (their q_G the predicted tag positions), about `p0`.
HeadingResult solve_heading(const std::vector<ReentryRange>& ranges, const Eigen::Vector3d& p0,
                            const ReentryCriteria& criteria);

}  // namespace liuw
