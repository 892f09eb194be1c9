// What every message -> struct conversion shares, whatever the serialisation (ROS1 messages from librosbag, or
// ROS1 / CDR bytes decoded by liuw): non-finite values and malformed anchor ids are DecodeErrors naming the
// message type and field. Internal to io/.
#pragma once

#include <cmath>
#include <cstdlib>
#include <string>

#include "liuw/core/config.hpp"
#include "liuw/io/pointcloud2.hpp"

namespace liuw::io::detail {

inline void check_finite(double v, const char* type, const std::string& field) {
  if (!std::isfinite(v)) throw DecodeError(std::string(type) + " field '" + field + "' is not finite");
}

/// "anchor_<id>" or "<id>", id a non-negative decimal integer of at most 9 digits.
inline int parse_anchor_id(const std::string& frame_id) {
  const std::string prefix = "anchor_";
  const std::string digits = frame_id.rfind(prefix, 0) == 0 ? frame_id.substr(prefix.size()) : frame_id;
  const bool all_digits =
      !digits.empty() && digits.size() <= 9 && digits.find_first_not_of("0123456789") == std::string::npos;
  if (!all_digits) {
    throw DecodeError("sensor_msgs/Range header.frame_id '" + frame_id + "' is not \"anchor_<id>\" or \"<id>\"");
  }
  return std::atoi(digits.c_str());
}

/// The decoder options that the LiDAR config asks for; intensity and ring, which the odometry does not use, are
/// not decoded (left 0).
inline DecodeOptions decode_options_of(const LidarConfig& config) {
  DecodeOptions options;
  options.intensity_and_ring = false;
  options.uniform_time_if_missing = config.time_policy == TimePolicy::kUniform;
  options.scan_period = config.scan_period;
  return options;
}

}  // namespace liuw::io::detail
