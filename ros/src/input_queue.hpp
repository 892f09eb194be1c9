// The node's hand-off between the subscriber callbacks and the single worker thread that feeds the Pipeline.
// Items leave in arrival order. IMU, wheel and UWB items are never dropped; clouds are bounded: pushing a cloud
// when max_clouds are already waiting drops the oldest waiting cloud (the worker has fallen behind). ROS-free,
// so that the tests can drive it.
//
// Clouds are queued undecoded (PendingScan): decoding ~30k points is the only costly conversion, and doing it
// on the callback thread would let a backlog build up at the transport, where ROS drops IMU messages too.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <variant>

#include "liuw/core/types.hpp"

namespace liuw::ros_node {

/// A received cloud, decoded by the worker when it pops it.
struct PendingScan {
  double stamp = 0.0;                  ///< header stamp [s]
  std::function<LidarScan()> decode;   ///< the conversion (io::to_scan); throws on a malformed cloud
};

using Measurement = std::variant<ImuSample, PendingScan, WheelSample, UwbRange, UwbPosition>;

/// One queued measurement and the ROS time (sim or wall) at which the callback received it.
struct QueueItem {
  Measurement measurement;
  double t_received = 0.0;
};

/// What push() did.
struct PushResult {
  bool dropped_cloud = false;  ///< the oldest waiting cloud was discarded to make room
  size_t size = 0;             ///< items waiting after the push
};

class InputQueue {
 public:
  /// max_clouds >= 1: clouds allowed to wait at once.
  explicit InputQueue(size_t max_clouds);

  /// Thread-safe; never blocks on the consumer. Ignored (returns size 0) after close().
  PushResult push(QueueItem item);
  /// Blocks until an item is available or the queue is closed and empty (then returns nullopt).
  std::optional<QueueItem> pop();
  /// Wakes pop(); items already queued are still delivered.
  void close();

  size_t size() const;
  size_t clouds_waiting() const;
  size_t clouds_dropped() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<QueueItem> items_;
  size_t max_clouds_;
  size_t clouds_waiting_ = 0;
  size_t clouds_dropped_ = 0;
  bool closed_ = false;
};

}  // namespace liuw::ros_node
