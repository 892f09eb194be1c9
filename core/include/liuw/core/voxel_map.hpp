// The incremental local map: hashed voxels (as Faster-LIO's iVox) holding up to max_points_per_voxel points each.
// Chosen over an incremental k-d tree: O(1) insertion and deletion, bounded memory by erasing voxels far from
// the robot, and a k-NN that only touches the 8 voxels around the query (exact within half a voxel edge); see
// docs/design.md and bench/bench_voxel_map.cpp for the measurement.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "liuw/core/config.hpp"

namespace liuw {

struct VoxelKey {
  int32_t x = 0, y = 0, z = 0;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
};

struct VoxelKeyHash {
  size_t operator()(const VoxelKey& k) const {
    return static_cast<size_t>((static_cast<uint64_t>(static_cast<uint32_t>(k.x)) * 73856093ULL) ^
                               (static_cast<uint64_t>(static_cast<uint32_t>(k.y)) * 19349669ULL) ^
                               (static_cast<uint64_t>(static_cast<uint32_t>(k.z)) * 83492791ULL));
  }
};

class VoxelMap {
 public:
  explicit VoxelMap(const MapConfig& config);

  /// Inserts points in G; a point closer than min_point_distance to a stored point of its voxel, or falling in a
  /// full voxel, is dropped. Returns the number inserted.
  size_t insert(const std::vector<Eigen::Vector3f>& points_G);
  /// k nearest neighbours of q among the 8 voxels around it (exact for neighbours within voxel_size / 2),
  /// sorted by distance, only those with squared distance <= max_dist2. Returns the count (<= k).
  int knn(const Eigen::Vector3f& q, int k, float max_dist2, Eigen::Vector3f* out, float* out_d2) const;
  /// Erases voxels whose centre is farther than radius from center (keeps the map local and bounded).
  size_t remove_far(const Eigen::Vector3d& center, double radius);

  size_t num_points() const { return num_points_; }
  size_t num_voxels() const { return voxels_.size(); }
  std::vector<Eigen::Vector3f> points() const;
  void clear();

 private:
  VoxelKey key_of(const Eigen::Vector3f& p) const;
  MapConfig cfg_;
  float inv_size_;
  std::unordered_map<VoxelKey, std::vector<Eigen::Vector3f>, VoxelKeyHash> voxels_;
  size_t num_points_ = 0;
};

}  // namespace liuw
