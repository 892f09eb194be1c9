// The incremental local map: hashed voxels (as Faster-LIO's iVox) holding up to max_points_per_voxel points each.
// Chosen over an incremental k-d tree: O(1) insertion and deletion, bounded memory by erasing voxels far from
// the robot, and a k-NN that only touches the 8 voxels around the query (exact within half a voxel edge); see
// docs/design.md and bench/bench_voxel_map.cpp for the measurement.
//
// Layout (docs/benchmarks.md, "The local map's layout"): an open-addressing hash table (linear probing, power-of-two
// size, at most half full) maps a voxel key to a slot; a slot's points lie contiguously in one slab, as x[cap],
// y[cap], z[cap], so that a query's distances to a voxel's points are one vectorisable loop. A k-NN costs 8 probes
// of a flat array instead of 8 bucket look-ups and pointer chases of an unordered_map of vectors. Points are visited
// in the same order as before (voxels dx, dy, dz; points in insertion order), so the neighbours and their order
// are the same.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "liuw/core/config.hpp"

namespace liuw {

struct VoxelKey {
  int32_t x = 0, y = 0, z = 0;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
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
  size_t num_voxels() const { return num_voxels_; }
  /// All stored points (voxel by voxel, in slot order).
  std::vector<Eigen::Vector3f> points() const;
  void clear();

 private:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;
  /// One hash-table entry: a voxel key and its slot (kNone = free entry).
  struct Entry {
    VoxelKey key;
    uint32_t slot = kNone;
  };

  VoxelKey key_of(const Eigen::Vector3f& p) const;
  size_t home(const VoxelKey& k) const;
  /// The slot of k, or kNone.
  uint32_t find(const VoxelKey& k) const;
  /// The slot of k, created (empty) if absent.
  uint32_t find_or_add(const VoxelKey& k);
  void erase_entry(size_t i);
  void rehash(size_t table_size);
  const float* xs(uint32_t slot) const { return coords_.data() + static_cast<size_t>(slot) * 3 * stride_; }
  float* xs(uint32_t slot) { return coords_.data() + static_cast<size_t>(slot) * 3 * stride_; }

  MapConfig cfg_;
  float inv_size_, size_;
  size_t cap_;                       ///< points per voxel (max_points_per_voxel)
  size_t stride_;                    ///< cap_ rounded up to a multiple of 4 (the length of x[], y[], z[])
  std::vector<Entry> table_;         ///< open addressing, size a power of two
  size_t mask_ = 0;
  int shift_ = 0;                    ///< 64 - log2(table size), for Fibonacci hashing
  std::vector<float> coords_;        ///< per slot: x[stride], y[stride], z[stride]; unused lanes at +inf
  std::vector<uint32_t> count_;      ///< per slot: stored points (0 for a free slot)
  std::vector<VoxelKey> slot_key_;   ///< per slot: its voxel
  std::vector<uint32_t> free_slots_; ///< slots of erased voxels, reused first
  size_t num_points_ = 0, num_voxels_ = 0;
};

}  // namespace liuw
