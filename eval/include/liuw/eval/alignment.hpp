// Umeyama least-squares alignment (Umeyama, IEEE PAMI 1991), as evo's geometry.umeyama_alignment.
#pragma once

#include <Eigen/Core>

#include "liuw/eval/trajectory.hpp"

namespace liuw::eval {

enum class AlignMode { kNone, kSe3, kSim3 };

/// y ~ scale * R * x + t.
struct Similarity {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1.0;
};

/// Minimises sum |y_i - (c R x_i + t)|^2 over R in SO(3), t, and c (c = 1 unless with_scale).
/// x, y: 3xN with N >= 2. Throws EvalError when the cross-covariance rank is < 2 (e.g. all points equal).
Similarity umeyama(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y, bool with_scale);

/// Applies S to every pose: p -> c R p + t, R_G_I -> R R_G_I (evo: scale, then transform).
void apply(const Similarity& S, Trajectory& traj);

/// Aligns `est` onto `ref` (same size, paired poses) and returns the transform used (identity for kNone).
Similarity align(const Trajectory& ref, Trajectory& est, AlignMode mode);

}  // namespace liuw::eval
