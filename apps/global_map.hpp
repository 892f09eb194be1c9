// The global map that `liuw run` and liuw_node save as map.pcd: every registered scan point in G, downsampled to
// one point (the first one seen) per cell of map.output_resolution. Unlike the filter's local map, nothing is
// ever removed from it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_set>
#include <vector>

namespace liuw::apps {

class GlobalMap {
 public:
  /// `resolution` > 0: the cell edge [m].
  explicit GlobalMap(double resolution);
  /// Adds the points of one scan in G; a point whose cell already holds one is dropped.
  void add(const std::vector<Eigen::Vector3f>& points_G);
  /// In insertion order: the map after the first k scans is a prefix of the map after more.
  const std::vector<Eigen::Vector3f>& points() const { return points_; }

 private:
  double inv_;
  std::unordered_set<uint64_t> cells_;
  std::vector<Eigen::Vector3f> points_;
};

}  // namespace liuw::apps
