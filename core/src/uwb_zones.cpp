#include "liuw/core/uwb_zones.hpp"

#include <limits>

namespace liuw {

std::vector<UwbZone> uwb_zones(const UwbConfig& c) {
  if (!c.zones.empty()) return c.zones;
  UwbZone z;
  z.radius = c.sphere_radius.value_or(kDefaultZoneRadius);
  if (c.sphere_center) {
    z.center = *c.sphere_center;
  } else if (!c.anchors.empty()) {
    for (const Anchor& a : c.anchors) z.center += a.p_G / static_cast<double>(c.anchors.size());
  }
  return {z};
}

std::vector<int> anchor_zones(const UwbConfig& c, const std::vector<UwbZone>& zones) {
  const int n = static_cast<int>(zones.size());
  std::vector<int> out;
  out.reserve(c.anchors.size());
  for (const Anchor& a : c.anchors) {
    if (a.zone != 0) {
      out.push_back(a.zone >= 1 && a.zone <= n ? a.zone - 1 : -1);
      continue;
    }
    if (n == 1) {
      out.push_back(0);
      continue;
    }
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int k = 0; k < n; ++k) {
      const double d = (a.p_G - zones[k].center).norm();
      if (d <= zones[k].radius && d < best_d) {
        best = k;
        best_d = d;
      }
    }
    out.push_back(best);
  }
  return out;
}

}  // namespace liuw
