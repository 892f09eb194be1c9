#include "global_map.hpp"

#include <cmath>

namespace liuw::apps {

GlobalMap::GlobalMap(double resolution) : inv_(1.0 / resolution) {}

void GlobalMap::add(const std::vector<Eigen::Vector3f>& points_G) {
  for (const auto& p : points_G) {
    const int64_t kx = static_cast<int64_t>(std::floor(p.x() * inv_)), ky = static_cast<int64_t>(std::floor(p.y() * inv_)),
                  kz = static_cast<int64_t>(std::floor(p.z() * inv_));
    const uint64_t key = (static_cast<uint64_t>(kx & 0x1FFFFF) << 42) | (static_cast<uint64_t>(ky & 0x1FFFFF) << 21) |
                         static_cast<uint64_t>(kz & 0x1FFFFF);
    if (cells_.insert(key).second) points_.push_back(p);
  }
}

}  // namespace liuw::apps
