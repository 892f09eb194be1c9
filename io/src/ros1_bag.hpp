// A ROS1 bag streamed through its index (bag_index_stream.hpp: rosbag::View's order without rosbag's in-memory
// index, for the bags `rosbag record` and `liuw sim` write), or opened through librosbag-storage, or through the
// salvage reader when it has no index (cut short), with its topics listed as a SourceInfo. Shared by BagReader (run) and the ROS1 container (inspect).
// Internal to io/, only in builds with ROS1.
#pragma once

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bag_index_stream.hpp"
#include "bag_salvage.hpp"
#include "container.hpp"
#include "liuw/io/source.hpp"

namespace liuw::io::detail {

struct Ros1Bag {
  /// Opens the bag: a missing, empty, non-bag or unreadable file is a BagError naming it. With `may_stream`, an
  /// indexed bag with uncompressed chunks of disjoint time ranges is streamed (`stream`), any other through rosbag.
  explicit Ros1Bag(const std::string& path, bool may_stream = true);

  /// Drops the stream and opens the bag through rosbag (the same info); nothing when it is not streamed.
  void use_rosbag();

  std::string path;
  std::unique_ptr<BagIndexStream> stream;  ///< set when the bag is streamed; `bag` is then not open
  rosbag::Bag bag;
  std::unique_ptr<BagSalvage> salvage;  ///< set when the bag has no index
  SourceInfo info;

 private:
  [[noreturn]] void fail(const std::string& why) const;
  void open_rosbag();
  void describe_chunks();
  void list_streamed_topics();
};

/// The time range of ros1_view (TIME_MIN to TIME_MAX when unbounded).
std::pair<ros::Time, ros::Time> ros1_bounds(const TimeWindow& window, const SourceInfo& info);

/// A view of `topics` (every topic when empty) of an indexed bag, seeked through its index to `window` (clamped
/// to the bag's span and widened by kSeekMargin: the caller applies the exact TimeWindow::contains).
std::unique_ptr<rosbag::View> ros1_view(rosbag::Bag& bag, const std::vector<std::string>& topics,
                                        const TimeWindow& window, const SourceInfo& info);

/// The messages of ros1_view(bag, topics, window, info) in its order, streamed; BagStreamError when the bag
/// turns out to be corrupt.
void ros1_stream(BagIndexStream& stream, const std::vector<std::string>& topics, const TimeWindow& window,
                 const SourceInfo& info, const std::function<void(const BagIndexStream::Message&)>& fn);

}  // namespace liuw::io::detail
