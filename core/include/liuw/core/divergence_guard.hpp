// Divergence guard: an update that failed (normal equations not positive definite) or left a non-finite or
// absurd state (|v| >= max_speed) is replaced by the epoch's prior when that is valid, else by the last good belief
// moved to the epoch's time (constant velocity), its uncertainty inflated for the time since.
#pragma once

#include "liuw/core/filter_state.hpp"
#include "liuw/core/ieskf.hpp"

namespace liuw {

class DivergenceGuard {
 public:
  enum class Outcome { kPosterior, kPrior, kLastGood };
  /// A usable belief: finite, with non-negative variances and |v| < max speed.
  static bool usable(const FilterState& belief);
  /// Keeps the posterior when the update succeeded and left a usable belief; else replaces `belief` by the epoch's
  /// `prior` when that is usable, else by the last accepted belief moved to the epoch's time.
  Outcome check(const UpdateResult& update, const FilterState& prior, FilterState& belief) const;
  /// What an outcome did, for the log: "the update is rejected, the prior kept".
  static const char* describe(Outcome outcome);
  /// Remembers a good belief.
  void accept(const FilterState& belief) { good_ = belief; }

 private:
  static constexpr double kMaxSpeed = 50.0;  // [m/s]: no mining vehicle moves this fast
  FilterState good_;
};

}  // namespace liuw
