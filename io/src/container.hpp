// A bag container read message by message, without decoding: the common ground of the ROS1, MCAP and rosbag2
// readers, used by the decoding source (decoding_source.cpp) and by `liuw inspect` (inspect.cpp).
// Internal to io/.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "liuw/io/source.hpp"
#include "wire.hpp"

namespace liuw::io::detail {

/// One serialised message; `data` is valid only during the callback.
struct RawMessage {
  const TopicInfo* topic = nullptr;
  double t = 0.0;  ///< bag (receive / log) time [s]
  const uint8_t* data = nullptr;
  size_t size = 0;
  Wire wire = Wire::kCdr;
  /// Where the message lies, for messages naming the record: container specific (see Container::describe).
  uint64_t where_a = 0, where_b = 0;
  int file = 0;  ///< index of the file of a split rosbag2 bag
};

/// Bag times [s] a read is limited to, both ends included; by default the whole bag.
struct TimeWindow {
  double from = -std::numeric_limits<double>::infinity();
  double to = std::numeric_limits<double>::infinity();
  bool contains(double t) const { return t >= from && t <= to; }
  bool bounded() const { return std::isfinite(from) || std::isfinite(to); }
};

/// How much wider than a window a container's index is queried [s]. Indexes hold integer nanoseconds; a window
/// is in double seconds (near 1.7e9 s a double resolves ~0.2 us), so the index query takes this margin and the
/// exact test is TimeWindow::contains on the message time in seconds, which every reader computes the same way
/// (seconds + 1e-9 * nanoseconds), so that every container delivers the same messages for the same window.
constexpr double kSeekMargin = 1e-6;

/// A read's progress through the visitor's window (clamped to the bag's span) for BagVisitor::on_progress:
/// at most one call per percent, and 1.0 at the end.
class ReadProgress {
 public:
  ReadProgress(const BagVisitor& v, const SourceInfo& in)
      : on_progress_(v.on_progress), from_(std::max(v.t_from, in.t_begin)), to_(std::min(v.t_to, in.t_end)) {}
  /// The window holds no part of the bag.
  bool empty() const { return !(from_ <= to_); }
  void at(double t) {
    if (!on_progress_) return;
    const double fraction = to_ > from_ ? (t - from_) / (to_ - from_) : 1.0;
    if (fraction < next_) return;
    on_progress_(fraction);
    next_ = fraction + 0.01;
  }
  void done() const {
    if (on_progress_) on_progress_(1.0);
  }

 private:
  const std::function<void(double)>& on_progress_;
  double from_, to_;
  double next_ = 0.0;
};

class Container {
 public:
  virtual ~Container() = default;
  const SourceInfo& info() const { return info_; }
  /// Calls `fn` for every message on `topics` (every topic when empty) whose bag time lies in `window`, in
  /// bag-time order; an index (when the container has one) skips what lies outside the window. A truncated or
  /// corrupt container ends with a BagError naming the file and record, after every message before it was
  /// delivered.
  virtual void read(const std::vector<std::string>& topics, const TimeWindow& window,
                    const std::function<void(const RawMessage&)>& fn) = 0;
  /// "record at byte 1234", "message 5 of the chunk at byte 1234", "messages row 17 of a_0.db3", ...
  virtual std::string describe(const RawMessage& m) const = 0;

  /// Problems found while reading (a chunk that fails its CRC, ...), each once; also kept in info().notes.
  std::function<void(const std::string&)> on_warning;

 protected:
  /// Records a problem once (at most 50 are kept) and passes it to on_warning prefixed with the path.
  void note(const std::string& text) {
    for (const std::string& n : info_.notes) {
      if (n == text) return;
    }
    if (info_.notes.size() >= 50) return;
    info_.notes.push_back(text);
    if (on_warning) on_warning(info_.path + ": " + text);
  }

  SourceInfo info_;
};

/// "#ROSBAG" / MCAP magic / rosbag2 folder or .db3: the container reader for `path`; BagError when it is none
/// of them (or a ROS1 bag in a build without ROS1).
std::unique_ptr<Container> open_container(const std::string& path);

std::unique_ptr<Container> open_mcap(const std::string& path);
std::unique_ptr<Container> open_rosbag2(const std::string& path);
/// ROS1 bags: in builds with ROS1 (ros1_container.cpp) through librosbag-storage; in builds without
/// (ros1_stub.cpp) a BagError saying what is missing.
std::unique_ptr<Container> open_ros1(const std::string& path);
std::unique_ptr<Source> open_ros1_source(const std::string& path, const TopicsConfig& topics, const LidarConfig& lidar);
bool ros1_built_in();

/// A container decoded for the topics of a config (decoding_source.cpp).
std::unique_ptr<Source> make_decoding_source(std::unique_ptr<Container> container, const TopicsConfig& topics,
                                             const LidarConfig& lidar);

/// The largest uncompressed chunk the MCAP reader accepts (1 GiB; the fuzzer lowers it).
void set_mcap_chunk_limit(uint64_t bytes);

/// "%.6f" of a time, as messages print it.
inline std::string fmt_time(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", t);
  return buf;
}

}  // namespace liuw::io::detail
