#include "liuw/core/degeneracy.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace liuw {
namespace {

void decompose(const Eigen::Matrix3d& Mxx, EigenNormalization normalization, Eigen::Vector3d& sigma,
               Eigen::Matrix3d& V) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (Mxx + Mxx.transpose()));  // eq. (16)
  // Eigen sorts ascending; the paper orders sigma_1 >= sigma_2 >= sigma_3.
  for (int i = 0; i < 3; ++i) {
    sigma(i) = std::max(es.eigenvalues()(2 - i), 0.0);
    V.col(i) = es.eigenvectors().col(2 - i);
  }
  if (normalization == EigenNormalization::kSqrt) {
    sigma = sigma.cwiseSqrt();
  } else if (normalization == EigenNormalization::kTrace) {  // dimensionless anisotropy in [1/3, 1], in variance units
    sigma = sigma.cwiseSqrt();
    const double tr = sigma.sum();
    if (tr > 0.0) sigma /= tr;
  }
}

}  // namespace

DegeneracyResult detect_degeneracy(const Eigen::Matrix<double, 6, 6>& B, const DegeneracyConfig& cfg) {
  const Eigen::Matrix<double, 6, 6> M = (cfg.matrix == DegeneracyMatrix::kB) ? B : Eigen::Matrix<double, 6, 6>(B.transpose() * B);
  DegeneracyResult res;
  decompose(M.topLeftCorner<3, 3>(), cfg.normalization, res.sigma_r, res.V_r);      // M_rr
  decompose(M.bottomRightCorner<3, 3>(), cfg.normalization, res.sigma_p, res.V_p);  // M_pp
  res.degenerate_p = res.sigma_p(0) >= cfg.threshold_p;  // eq. (17)
  res.degenerate_r = res.sigma_r(0) >= cfg.threshold_r;
  if (cfg.combine == DegeneracyCombine::kAnd)
    res.degenerate = res.degenerate_p && res.degenerate_r;
  else if (cfg.combine == DegeneracyCombine::kTranslation)
    res.degenerate = res.degenerate_p;
  else
    res.degenerate = res.degenerate_p || res.degenerate_r;
  return res;
}

DegeneracyResult degenerate_without_lidar(const DegeneracyResult& last) {
  DegeneracyResult d = last;
  d.sigma_p = Eigen::Vector3d(1.0, 0.0, 0.0);
  d.sigma_r = Eigen::Vector3d(1.0, 0.0, 0.0);
  d.degenerate_p = d.degenerate_r = d.degenerate = true;
  return d;
}

}  // namespace liuw
