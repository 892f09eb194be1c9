// Reads a ROS1 bag with librosbag-storage (no ROS master) and hands the core's plain structs to a visitor in
// bag-time order. Topics and accepted types come from TopicsConfig; an empty topic name disables that sensor.
#pragma once

#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "liuw/core/config.hpp"
#include "liuw/core/types.hpp"

namespace liuw::io {

class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BagVisitor {
  std::function<void(const ImuSample&)> on_imu;
  std::function<void(LidarScan&&)> on_scan;
  std::function<void(const WheelSample&)> on_wheel;
  std::function<void(const UwbRange&)> on_uwb_range;
  std::function<void(const UwbPosition&)> on_uwb_position;
  /// Called now and then with the fraction of the bag's time span (of the window, when set) read so far.
  std::function<void(double fraction)> on_progress;
  /// Time window: only messages whose bag time lies in [t_from, t_to] (absolute seconds, both inclusive) are
  /// read. An indexed bag is seeked through its index, so nothing outside the window is read or decoded.
  double t_from = -std::numeric_limits<double>::infinity();
  double t_to = std::numeric_limits<double>::infinity();
};

struct BagSummary {
  double t_begin = 0.0, t_end = 0.0;
  size_t imu = 0, scans = 0, wheel = 0, uwb_ranges = 0, uwb_positions = 0;
  size_t skipped = 0;  ///< messages that failed to decode (each reported through on_warning)
};

class BagReader {
 public:
  /// Opens the bag and checks topics: a missing/corrupt file, a missing IMU or LiDAR topic, or a topic of
  /// another type is a BagError naming the file and topic. Optional sensors (wheel, UWB) only warn when absent.
  BagReader(const std::string& path, const TopicsConfig& topics, const LidarConfig& lidar);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  /// Reads the whole bag. A message that fails to decode is skipped and reported via on_warning
  /// (topic, time, reason); a truncated bag ends the read with a BagError after delivering what was read.
  BagSummary read(const BagVisitor& visitor);

  /// Bag time of the first and of the last message (any topic) [s]; duration() = t_end() - t_begin().
  double t_begin() const;
  double t_end() const;
  double duration() const;
  std::function<void(const std::string&)> on_warning;

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace liuw::io
