// The global map of `liuw run` (map.pcd): one point per map.output_resolution cell, the first point that falls in
// it, written to disk as cells are first seen (io::PcdStreamWriter), so that memory does not grow with the points.
// What is kept is one bit per cell, in blocks of 8 x 8 x 8 cells that hold at least one point (about 80 bytes per
// block, ~1 MB for a 1 km roadway), instead of every point and an unordered_set of every cell.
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
  /// `path` empty: nothing is kept or written.
  GlobalMap(double resolution, const std::string& path);
  void add(const std::vector<Eigen::Vector3f>& points_G);
  /// Writes map.pcd (the points of the cells, in the order they were first seen). Throws io::FileError.
  void finish();
  size_t size() const { return out_ ? out_->size() : 0; }

 private:
  double inv_;
  std::unordered_map<uint64_t, std::array<uint64_t, 8>> blocks_;  ///< block key -> 512 cell bits
  std::unique_ptr<io::PcdStreamWriter> out_;
};

}  // namespace liuw::apps
