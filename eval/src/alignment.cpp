#include "liuw/eval/alignment.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <limits>

#include "liuw/eval/eval_error.hpp"

namespace liuw::eval {

Similarity umeyama(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y, bool with_scale) {
  if (x.cols() != y.cols() || x.cols() < 2) {
    throw EvalError("Umeyama alignment needs two equally sized point sets with at least 2 points");
  }
  const double n = static_cast<double>(x.cols());
  const Eigen::Vector3d mean_x = x.rowwise().mean();  // eq. 34, 35
  const Eigen::Vector3d mean_y = y.rowwise().mean();
  const Eigen::Matrix3Xd xc = x.colwise() - mean_x;
  const Eigen::Matrix3Xd yc = y.colwise() - mean_y;
  const double sigma_x = xc.squaredNorm() / n;             // eq. 36
  const Eigen::Matrix3d cov_xy = yc * xc.transpose() / n;  // eq. 38
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov_xy, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  const int rank = static_cast<int>((d.array() > std::numeric_limits<double>::epsilon()).count());
  if (rank < 2) throw EvalError("degenerate point sets (collinear or identical): Umeyama alignment impossible");
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();  // eq. 43
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) S(2, 2) = -1.0;
  Similarity result;
  result.R = svd.matrixU() * S * svd.matrixV().transpose();  // eq. 40
  result.scale = with_scale ? (d.asDiagonal() * S).trace() / sigma_x : 1.0;  // eq. 42
  result.t = mean_y - result.scale * result.R * mean_x;                     // eq. 41
  return result;
}

void apply(const Similarity& S, Trajectory& traj) {
  for (Pose& pose : traj.poses) {
    pose.p_G_I = S.scale * S.R * pose.p_G_I + S.t;
    pose.R_G_I = S.R * pose.R_G_I;
  }
}

Similarity align(const Trajectory& ref, Trajectory& est, AlignMode mode) {
  if (mode == AlignMode::kNone) return Similarity{};
  const Similarity S = umeyama(positions(est), positions(ref), mode == AlignMode::kSim3);
  apply(S, est);
  return S;
}

}  // namespace liuw::eval
