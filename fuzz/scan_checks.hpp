// The invariants every decoded scan must keep, shared by the fuzz harnesses (a broken one aborts).
#pragma once

#include <cmath>
#include <cstdlib>

#include "liuw/core/types.hpp"

namespace liuw::fuzz {

inline void check_scan(const LidarScan& s) {
  if (!std::isfinite(s.t_start) || !std::isfinite(s.t_end) || s.t_end < s.t_start) std::abort();
  const double span = s.t_end - s.t_start;
  for (const LidarPoint& p : s.points) {
    if (!p.p_L.allFinite() || !std::isfinite(p.dt) || p.dt < 0.0f) std::abort();
    if (static_cast<double>(p.dt) > span + 1e-6) std::abort();
  }
}

}  // namespace liuw::fuzz
