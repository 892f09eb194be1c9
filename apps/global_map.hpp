// The global map that `liuw run` and liuw_node save as map.pcd: every registered scan point in G, downsampled to
// one point (the first one seen) per cell of map.output_resolution. Unlike the filter's local map, nothing is
// ever removed from it. The points go to disk as their cell is first seen (io::PcdStreamWriter), so that memory
// does not grow with the points; what is kept is one bit per cell, in blocks of 8 x 8 x 8 cells that hold at
// least one point (about 80 bytes per block, ~1 MB for a 1 km roadway), instead of every point and an
// unordered_set of every cell.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "liuw/io/writers.hpp"

namespace liuw::apps {

class GlobalMap {
 public:
  /// `resolution` > 0: the cell edge [m]. `path`: the map.pcd to write (its points stream to `path`.part);
  /// empty: nothing is kept or written. Throws io::FileError when the part file cannot be created.
  GlobalMap(double resolution, const std::string& path);
  /// Adds the points of one scan in G; a point whose cell already holds one is dropped.
  void add(const std::vector<Eigen::Vector3f>& points_G);
  /// (Re)writes map.pcd whole through a temporary file and a rename (the points of the cells in the order they
  /// were first seen: the map saved after the first k scans is a prefix of the map saved after more); more
  /// points may be added after it. Throws io::FileError.
  void save();
  size_t size() const { return out_ ? out_->size() : 0; }

 private:
  double inv_;
  std::unordered_map<uint64_t, std::array<uint64_t, 8>> blocks_;  ///< block key -> 512 cell bits
  std::unique_ptr<io::PcdStreamWriter> out_;
};

}  // namespace liuw::apps
