// A ROS1 bag opened through librosbag-storage, or through the salvage reader when it has no index (cut short),
// with its topics listed as a SourceInfo. Shared by BagReader (run) and the ROS1 container (inspect).
// Internal to io/, only in builds with ROS1.
#pragma once

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <memory>
#include <string>
#include <vector>

#include "bag_salvage.hpp"
#include "container.hpp"
#include "liuw/io/source.hpp"

namespace liuw::io::detail {

struct Ros1Bag {
  /// Opens the bag: a missing, empty, non-bag or unreadable file is a BagError naming it.
  explicit Ros1Bag(const std::string& path);

  std::string path;
  rosbag::Bag bag;
  std::unique_ptr<BagSalvage> salvage;  ///< set when the bag has no index
  SourceInfo info;
};

/// A view of `topics` (every topic when empty) of an indexed bag, seeked through its index to `window` (clamped
/// to the bag's span and widened by kSeekMargin: the caller applies the exact TimeWindow::contains).
std::unique_ptr<rosbag::View> ros1_view(rosbag::Bag& bag, const std::vector<std::string>& topics,
                                        const TimeWindow& window, const SourceInfo& info);

}  // namespace liuw::io::detail
