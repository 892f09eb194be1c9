#include "liuw/core/divergence_guard.hpp"

namespace liuw {

bool DivergenceGuard::usable(const FilterState& b) {
  return b.x.all_finite() && b.P.allFinite() && b.P.diagonal().minCoeff() >= 0.0 && b.x.v_G_I.norm() < kMaxSpeed;
}

DivergenceGuard::Outcome DivergenceGuard::check(const UpdateResult& up, const FilterState& prior, FilterState& b) const {
  if (up.ok && usable(b)) return Outcome::kPosterior;
  if (usable(prior)) {
    const double t = b.t;
    b = prior;
    b.t = t;
    return Outcome::kPrior;
  }
  // The last good belief at the epoch's time: moved with its velocity, its position and velocity variance inflated
  // (an IMU that produced an absurd state cannot be trusted for the motion since).
  const double dt = std::max(0.0, b.t - good_.t);
  const double t = b.t;
  b = good_;
  b.t = t;
  b.x.p_G_I += b.x.v_G_I * dt;
  b.P.block<3, 3>(idx::kPos, idx::kPos) += (0.01 + 0.25 * dt * dt) * Eigen::Matrix3d::Identity();
  b.P.block<3, 3>(idx::kVel, idx::kVel) += 0.25 * Eigen::Matrix3d::Identity();
  return Outcome::kLastGood;
}

const char* DivergenceGuard::describe(Outcome o) {
  switch (o) {
    case Outcome::kPosterior: return "the posterior is kept";
    case Outcome::kPrior: return "the update is rejected, the prior kept";
    case Outcome::kLastGood: return "re-initialising from the last good state";
  }
  return "?";
}

}  // namespace liuw
