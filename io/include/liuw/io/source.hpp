// Where `liuw run`, `bench` and `inspect` read sensor data from: a ROS1 bag (librosbag-storage; only in builds
// with ROS1), a ROS 2 bag (a rosbag2 folder with metadata.yaml and sqlite3 .db3 or .mcap files, or a .db3 file)
// or an MCAP file, chosen from what the path is. Every source hands the core's plain structs to a BagVisitor in
// bag-time order, with the same config keys (TopicsConfig, LidarConfig) and the same rules for bad input:
// an unusable file or topic is a BagError naming the file and topic; a message that fails to decode is skipped
// and reported through on_warning (file, topic, time, record, reason); a truncated file ends the read with a
// BagError after delivering what was read.
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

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
  /// read. An indexed container is seeked through its index (a ROS1 bag's index, an MCAP chunk index, the
  /// timestamp index of a rosbag2 .db3), so nothing outside the window is decoded; an unindexed one is read
  /// from its start and filtered.
  double t_from = -std::numeric_limits<double>::infinity();
  double t_to = std::numeric_limits<double>::infinity();
};

struct BagSummary {
  double t_begin = 0.0, t_end = 0.0;
  size_t imu = 0, scans = 0, wheel = 0, uwb_ranges = 0, uwb_positions = 0;
  size_t skipped = 0;  ///< messages that failed to decode (each reported through on_warning)
};

/// One topic (and message type) of a bag, as its container lists it.
struct TopicInfo {
  std::string name;
  std::string type;      ///< as the bag spells it: "sensor_msgs/Imu" (ROS1) or "sensor_msgs/msg/Imu" (ROS 2)
  std::string encoding;  ///< serialisation: "ros1" or "cdr"
  size_t count = 0;      ///< messages
  double t_begin = 0.0, t_end = 0.0;  ///< bag times of its first and last message [s] (0 when not known)
  std::string definition;             ///< the message definition the bag carries ("" when it carries none)
};

/// What a bag is and holds, from its index or summary (or a scan of the file when it has none).
struct SourceInfo {
  std::string path;
  std::string format;      ///< "ROS1 bag", "MCAP" or "rosbag2 sqlite3"
  std::string details;     ///< e.g. "version 2.0, chunks: lz4 x 3" or "summary with chunk index, chunks: zstd x 40"
  bool indexed = true;     ///< the container's index / summary was used (false: the file was scanned)
  bool truncated = false;  ///< the file ends before its end record; `truncation` says where
  std::string truncation;
  double t_begin = 0.0, t_end = 0.0;  ///< first and last message time [s]
  std::vector<TopicInfo> topics;      ///< sorted by topic name
  std::vector<std::string> notes;     ///< anything unusual the reader noticed (also sent as warnings by read())
};

/// A bag opened for the topics of a config.
class Source {
 public:
  virtual ~Source() = default;
  /// Reads the bag, or the visitor's time window of it (see the file comment for what is skipped and what ends
  /// the read).
  virtual BagSummary read(const BagVisitor& visitor) = 0;
  virtual const SourceInfo& info() const = 0;
  /// Bag time of the first and of the last message (any topic) [s]; duration() = t_end() - t_begin().
  double t_begin() const { return info().t_begin; }
  double t_end() const { return info().t_end; }
  double duration() const { return t_end() - t_begin(); }
  std::function<void(const std::string&)> on_warning;
};

/// Opens `path` as a ROS1 bag (.bag, or any file starting with "#ROSBAG"), an MCAP file (magic bytes), a rosbag2
/// folder (metadata.yaml) or a rosbag2 .db3 file, and checks the topics: a missing or unreadable path, an unknown
/// format, a missing IMU or LiDAR topic, or a topic of another type is a BagError naming the file and topic
/// (raw LiDAR packets, e.g. velodyne_msgs/VelodyneScan, are named as such with the driver that converts them).
/// Optional sensors (wheel, UWB) only warn when absent.
std::unique_ptr<Source> open_source(const std::string& path, const TopicsConfig& topics, const LidarConfig& lidar);

/// False in builds without ROS1 (-DLIUW_BUILD_ROS=OFF): ROS1 bags are then a BagError that says so.
bool ros1_supported();

}  // namespace liuw::io
