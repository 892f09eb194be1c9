#include "liuw/core/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace liuw {

std::vector<LidarPoint> preprocess_scan(const LidarScan& scan, const LidarConfig& cfg) {
  const float blind2 = static_cast<float>(cfg.blind * cfg.blind);
  const float max2 = static_cast<float>(cfg.max_range * cfg.max_range);
  const size_t stride = static_cast<size_t>(std::max(1, cfg.point_stride));
  const float inv = cfg.voxel_size > 0.0 ? static_cast<float>(1.0 / cfg.voxel_size) : 0.0f;
  std::vector<LidarPoint> out;
  out.reserve(scan.points.size() / stride / 2 + 16);
  // key -> index in out; the kept point is the one nearest the voxel centre.
  std::unordered_map<uint64_t, uint32_t> cells;
  cells.reserve(scan.points.size() / stride);
  for (size_t i = 0; i < scan.points.size(); i += stride) {
    const LidarPoint& pt = scan.points[i];
    const float r2 = pt.p_L.squaredNorm();
    if (!(r2 >= blind2 && r2 <= max2)) continue;  // also drops NaN
    if (inv == 0.0f) {
      out.push_back(pt);
      continue;
    }
    const Eigen::Vector3f f = pt.p_L * inv;
    const int64_t kx = static_cast<int64_t>(std::floor(f.x())), ky = static_cast<int64_t>(std::floor(f.y())),
                  kz = static_cast<int64_t>(std::floor(f.z()));
    const uint64_t key = (static_cast<uint64_t>(kx & 0x1FFFFF) << 42) | (static_cast<uint64_t>(ky & 0x1FFFFF) << 21) |
                         static_cast<uint64_t>(kz & 0x1FFFFF);
    const Eigen::Vector3f c(static_cast<float>(kx) + 0.5f, static_cast<float>(ky) + 0.5f, static_cast<float>(kz) + 0.5f);
    const float d = (f - c).squaredNorm();
    auto [it, inserted] = cells.try_emplace(key, static_cast<uint32_t>(out.size()));
    if (inserted) {
      out.push_back(pt);
    } else {
      LidarPoint& kept = out[it->second];
      if ((kept.p_L * inv - c).squaredNorm() > d) kept = pt;
    }
  }
  return out;
}

}  // namespace liuw
