#include "liuw/core/divergence_guard.hpp"

namespace liuw {

bool DivergenceGuard::valid(const UpdateResult& up, const FilterState& b) const {
  return up.ok && b.x.all_finite() && b.P.allFinite() && b.P.diagonal().minCoeff() >= 0.0 &&
         b.x.v_G_I.norm() < kMaxSpeed;
}

bool DivergenceGuard::check(const UpdateResult& up, FilterState& b) const {
  if (valid(up, b)) return true;
  restore(b);
  return false;
}

void DivergenceGuard::restore(FilterState& b) const {
  b.x = good_.x;
  b.P = good_.P;
  b.P.block<3, 3>(idx::kPos, idx::kPos) += 0.01 * Eigen::Matrix3d::Identity();
  b.P.block<3, 3>(idx::kVel, idx::kVel) += 0.25 * Eigen::Matrix3d::Identity();
}

}  // namespace liuw
