#include "liuw/core/voxel_map.hpp"

#include <algorithm>
#include <cmath>

namespace liuw {

VoxelMap::VoxelMap(const MapConfig& config) : cfg_(config), inv_size_(1.0f / static_cast<float>(config.voxel_size)) {
  voxels_.reserve(1 << 16);
}

VoxelKey VoxelMap::key_of(const Eigen::Vector3f& p) const {
  return {static_cast<int32_t>(std::floor(p.x() * inv_size_)), static_cast<int32_t>(std::floor(p.y() * inv_size_)),
          static_cast<int32_t>(std::floor(p.z() * inv_size_))};
}

size_t VoxelMap::insert(const std::vector<Eigen::Vector3f>& points_G) {
  const float min_d2 = static_cast<float>(cfg_.min_point_distance * cfg_.min_point_distance);
  const size_t cap = static_cast<size_t>(cfg_.max_points_per_voxel);
  size_t n = 0;
  for (const auto& p : points_G) {
    if (!p.allFinite()) continue;
    auto& vox = voxels_[key_of(p)];
    if (vox.size() >= cap) continue;
    bool close = false;
    for (const auto& s : vox)
      if ((s - p).squaredNorm() < min_d2) {
        close = true;
        break;
      }
    if (close) continue;
    if (vox.empty()) vox.reserve(cap);
    vox.push_back(p);
    ++n;
  }
  num_points_ += n;
  return n;
}

int VoxelMap::knn(const Eigen::Vector3f& q, int k, float max_dist2, Eigen::Vector3f* out, float* out_d2) const {
  // The 2x2x2 block of voxels covering [q - s/2, q + s/2].
  const int32_t bx = static_cast<int32_t>(std::floor(q.x() * inv_size_ - 0.5f));
  const int32_t by = static_cast<int32_t>(std::floor(q.y() * inv_size_ - 0.5f));
  const int32_t bz = static_cast<int32_t>(std::floor(q.z() * inv_size_ - 0.5f));
  int n = 0;
  for (int32_t dx = 0; dx < 2; ++dx)
    for (int32_t dy = 0; dy < 2; ++dy)
      for (int32_t dz = 0; dz < 2; ++dz) {
        const auto it = voxels_.find({bx + dx, by + dy, bz + dz});
        if (it == voxels_.end()) continue;
        for (const auto& p : it->second) {
          const float d2 = (p - q).squaredNorm();
          if (d2 > max_dist2) continue;
          if (n == k && d2 >= out_d2[k - 1]) continue;
          // Insertion into the sorted list of the best k.
          int i = (n < k) ? n++ : k - 1;
          while (i > 0 && out_d2[i - 1] > d2) {
            out_d2[i] = out_d2[i - 1];
            out[i] = out[i - 1];
            --i;
          }
          out_d2[i] = d2;
          out[i] = p;
        }
      }
  return n;
}

size_t VoxelMap::remove_far(const Eigen::Vector3d& center, double radius) {
  const double r2 = radius * radius;
  const double s = cfg_.voxel_size;
  size_t removed = 0;
  for (auto it = voxels_.begin(); it != voxels_.end();) {
    const Eigen::Vector3d c((it->first.x + 0.5) * s, (it->first.y + 0.5) * s, (it->first.z + 0.5) * s);
    if ((c - center).squaredNorm() > r2) {
      num_points_ -= it->second.size();
      it = voxels_.erase(it);
      ++removed;
    } else {
      ++it;
    }
  }
  return removed;
}

std::vector<Eigen::Vector3f> VoxelMap::points() const {
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(num_points_);
  for (const auto& kv : voxels_) pts.insert(pts.end(), kv.second.begin(), kv.second.end());
  return pts;
}

void VoxelMap::clear() {
  voxels_.clear();
  num_points_ = 0;
}

}  // namespace liuw
