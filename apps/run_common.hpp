// What `liuw run` and `liuw bench` share: loading the run's config, feeding a bag to the pipeline, and the small
// formatting helpers of their summaries.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/pipeline.hpp"
#include "liuw/io/source.hpp"

namespace liuw::apps {

/// Nearest-rank percentile (q in [0, 1]) of v; 0 for an empty v.
double percentile(std::vector<double> v, double q);

/// The absolute path of `name` in the bag's folder, or "" if there is no such file.
std::string bag_sibling(const std::string& bag, const std::string& name);

/// Loads and validates the config at `path` after `adjust` (the command line's overrides) has run on it, and
/// clears the topics of the sensors it disables, so the bag reader neither requires nor decodes them. On an error
/// prints "liuw <command>: error: ..." (naming file, key and line) and returns false.
bool load_run_config(const std::string& path, const char* command, const std::function<void(Config&)>& adjust,
                     Config& cfg);

/// A bag visitor that feeds every message to `pipe`, each call made through `wrap(f)` (e.g. to time it).
template <class Wrap>
io::BagVisitor pipeline_visitor(Pipeline& pipe, Wrap wrap) {
  io::BagVisitor vis;
  vis.on_imu = [&pipe, wrap](const ImuSample& s) { wrap([&] { pipe.feed_imu(s); }); };
  vis.on_scan = [&pipe, wrap](LidarScan&& s) { wrap([&] { pipe.feed_scan(std::move(s)); }); };
  vis.on_wheel = [&pipe, wrap](const WheelSample& s) { wrap([&] { pipe.feed_wheel(s); }); };
  vis.on_uwb_range = [&pipe, wrap](const UwbRange& s) { wrap([&] { pipe.feed_uwb_range(s); }); };
  vis.on_uwb_position = [&pipe, wrap](const UwbPosition& s) { wrap([&] { pipe.feed_uwb_position(s); }); };
  return vis;
}

}  // namespace liuw::apps
