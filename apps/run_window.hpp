// `liuw run --start S --duration D`: process part of a bag, S seconds after its first message for D seconds
// (as `rosbag play -s S -u D`). The filter starts from rest, so a window must begin with the robot at rest;
// and a surveyed start pose (init.p_G_I, init.yaw_deg) is the pose at the bag's start, so it does not hold
// for a window that starts later.
#pragma once

#include <string>
#include <vector>

#include "liuw/core/config.hpp"

namespace liuw::apps {

struct RunWindow {
  double start = 0.0;     ///< [s after the bag's first message]
  double duration = 0.0;  ///< [s]; 0: to the end of the bag
};

/// Checks the window against the bag (first and last message at t_begin, t_end) and, for start > 0, that the
/// robot is at rest at the start (rest_check.hpp, on the bag's IMU and wheel topics in `topics`). Returns ""
/// when the window is usable, else the error message; a window that does not begin at rest names the nearest
/// rest and the --start values that would work.
std::string check_window(const std::string& bag, const Config& cfg, const TopicsConfig& topics, double t_begin,
                         double t_end, const RunWindow& window);

/// For start > 0: the start pose is unknown in G, so the surveyed pose is not used (init.p_G_I and init.yaw_deg
/// cleared: a local frame at the window start), and neither is the UWB, whose anchors are surveyed in G.
/// Returns the notes to print (empty for start 0).
std::vector<std::string> adapt_config_to_window(Config& cfg, const RunWindow& window);

}  // namespace liuw::apps
