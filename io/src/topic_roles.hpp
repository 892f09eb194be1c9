// Which message types liuw reads for which sensor, and the check of a config's topics against what a bag holds.
// Shared by every reader, so that the same config on the same drive gives the same errors from every container.
// Internal to io/.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/io/source.hpp"

namespace liuw::io::detail {

enum class Kind { kImu, kCloud, kLivox, kWheelOdometry, kWheelTwist, kUwbRange, kUwbPosition };

/// ROS 2's "pkg/msg/Type" as ROS1's "pkg/Type" (other names unchanged).
std::string ros1_type_name(const std::string& type);
/// The kind of a message type liuw decodes, or nothing.
std::optional<Kind> kind_of_type(const std::string& type);
/// For message types that look like sensor data liuw does not read (raw LiDAR packets, 2D scans, ...): what they
/// are and which driver converts them, e.g. "raw Velodyne packets, not points: ..."; "" for other types.
std::string unsupported_type_note(const std::string& type);

struct TopicSelection {
  std::map<std::string, Kind> kinds;  ///< topic -> how to decode it
  std::vector<std::string> warnings;  ///< optional sensors that are absent
};

/// Checks `config` against `topics` (the bag's list): the LiDAR and IMU topics must exist with an accepted type
/// and messages; wheel and UWB topics only warn when absent. Throws BagError starting with "<path>: ".
TopicSelection select_topics(const std::string& path, const std::vector<TopicInfo>& topics, const TopicsConfig& config);

}  // namespace liuw::io::detail
