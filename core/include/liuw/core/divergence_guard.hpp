// Divergence guard: an update that failed (normal equations not positive definite) or left a non-finite or
// absurd state (|v| >= max_speed) is replaced by the last good belief, with its uncertainty inflated.
#pragma once

#include "liuw/core/filter_state.hpp"
#include "liuw/core/ieskf.hpp"

namespace liuw {

class DivergenceGuard {
 public:
  /// Whether the update result and the belief after it are usable.
  bool valid(const UpdateResult& update, const FilterState& belief) const;
  /// valid(), and when not, replaces `belief` by the last accepted one, its position and velocity variance inflated.
  bool check(const UpdateResult& update, FilterState& belief) const;
  /// Replaces `belief` by the last accepted one, its position and velocity variance inflated.
  void restore(FilterState& belief) const;
  /// Remembers a valid belief.
  void accept(const FilterState& belief) { good_ = belief; }

 private:
  static constexpr double kMaxSpeed = 50.0;  // [m/s]: no mining vehicle moves this fast
  FilterState good_;
};

}  // namespace liuw
