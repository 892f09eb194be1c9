// Reads a ROS1 bag with librosbag-storage (no ROS master) and hands the core's plain structs to a visitor in
// bag-time order. Topics and accepted types come from TopicsConfig; an empty topic name disables that sensor.
// Only in builds with ROS1; open_source() (source.hpp) picks it for ROS1 bags.
#pragma once

#include <string>

#include "liuw/io/source.hpp"

namespace liuw::io {

class BagReader : public Source {
 public:
  /// Opens the bag and checks topics: a missing/corrupt file, a missing IMU or LiDAR topic, or a topic of
  /// another type is a BagError naming the file and topic. Optional sensors (wheel, UWB) only warn when absent.
  BagReader(const std::string& path, const TopicsConfig& topics, const LidarConfig& lidar);
  ~BagReader() override;
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  /// Reads the bag, or the visitor's window of it (through the bag's index; an unindexed bag is filtered). A
  /// message that fails to decode is skipped and reported via on_warning (topic, time, reason); a truncated bag
  /// ends the read with a BagError after delivering what was read.
  BagSummary read(const BagVisitor& visitor) override;

  const SourceInfo& info() const override;

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace liuw::io
