#include "run_window.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>

#include "liuw/io/source.hpp"
#include "rest_check.hpp"

namespace liuw::apps {
namespace {

struct Motion {
  std::vector<ImuSample> imu;
  std::vector<WheelSample> wheel;
};

/// The IMU and wheel samples of the bag whose bag time lies in [from, to] (absolute).
Motion read_motion(const std::string& bag, const Config& cfg, const TopicsConfig& topics, double from, double to) {
  TopicsConfig only;
  only.imu = topics.imu;
  only.wheel = topics.wheel;
  only.lidar.clear();
  only.uwb_range.clear();
  only.uwb_position.clear();
  const std::unique_ptr<io::Source> reader = io::open_source(bag, only, cfg.lidar);
  Motion m;
  io::BagVisitor v;
  v.on_imu = [&m](const ImuSample& s) { m.imu.push_back(s); };
  v.on_wheel = [&m](const WheelSample& s) { m.wheel.push_back(s); };
  v.t_from = from;
  v.t_to = to;
  try {
    reader->read(v);
  } catch (const io::BagError&) {
    // A truncated bag: what was read up to the cut is delivered; the run itself reports the truncation.
  }
  const auto by_time = [](const auto& a, const auto& b) { return a.t < b.t; };
  std::stable_sort(m.imu.begin(), m.imu.end(), by_time);
  std::stable_sort(m.wheel.begin(), m.wheel.end(), by_time);
  return m;
}

std::string seconds(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

}  // namespace

std::string check_window(const std::string& bag, const Config& cfg, const TopicsConfig& topics, double t_begin,
                         double t_end, const RunWindow& window) {
  const double span = t_end - t_begin;
  if (!(window.start >= 0.0) || !std::isfinite(window.start)) return "--start must be >= 0 s";
  if (!(window.duration >= 0.0) || !std::isfinite(window.duration)) return "--duration must be > 0 s";
  if (window.start >= span) {
    return "--start " + seconds(window.start) + " s is at or past the end of " + bag + " (" + seconds(span) +
           " s after its first message)";
  }
  if (window.start == 0.0) return "";  // the pipeline waits for the first rest itself

  RestTest test;
  test.stationary_time = cfg.init.stationary_time;
  test.max_accel_std = cfg.init.max_accel_std;
  const double t_start = t_begin + window.start;
  // Margin: the interval starts at the first IMU sample at or after t_start and needs stationary_time of data.
  const Motion near = read_motion(bag, cfg, topics, t_start, t_start + test.stationary_time + 1.0);
  const RestVerdict verdict = test_rest(near.imu, near.wheel, t_start, test);
  if (verdict.at_rest) return "";

  // Not at rest: look for the nearest rest, first within a minute of the start, then in the whole bag.
  std::string where = "within 60 s";
  Motion around = read_motion(bag, cfg, topics, t_start - 60.0, t_start + 60.0 + test.stationary_time);
  std::vector<RestInterval> rests = rest_intervals(around.imu, around.wheel, test);
  if (rests.empty()) {
    where = "in the bag";
    around = read_motion(bag, cfg, topics, t_begin, t_end);
    rests = rest_intervals(around.imu, around.wheel, test);
  }
  std::string message = "--start " + seconds(window.start) + " s: the robot is not at rest there (" + verdict.reason +
                        "), and the filter must start at rest (init.stationary_time = " +
                        seconds(test.stationary_time) + " s of still IMU, zero velocity). ";
  const std::optional<double> best = nearest_rest_start(rests, t_start);
  if (!best) return message + "There is no rest " + where + ".";
  const auto it = std::find_if(rests.begin(), rests.end(),
                               [&](const RestInterval& r) { return *best >= r.first_start && *best <= r.last_start; });
  message += "The nearest rest is " + seconds(it->first_start - t_begin) + " .. " +
             seconds(it->last_start + test.stationary_time - t_begin) + " s: use --start " +
             seconds(*best - t_begin);
  if (it->last_start > it->first_start) {
    message += " (or any start in " + seconds(it->first_start - t_begin) + " .. " + seconds(it->last_start - t_begin) +
               " s)";
  }
  return message;
}

std::vector<std::string> adapt_config_to_window(Config& cfg, const RunWindow& window) {
  std::vector<std::string> notes;
  if (window.start == 0.0) return notes;
  const std::string at = "--start " + seconds(window.start) + " s";
  if (cfg.init.p_G_I || cfg.init.yaw_deg) {
    notes.push_back("init.p_G_I and init.yaw_deg are the surveyed pose at the bag's start, not at " + at +
                    ": not used; the trajectory is in a local frame (origin and heading of the IMU at the window "
                    "start, z up)");
    cfg.init.p_G_I.reset();
    cfg.init.yaw_deg.reset();
  }
  if (cfg.uwb.enabled && !cfg.uwb.anchors.empty()) {
    notes.push_back("the UWB anchors are surveyed in G, and the pose in G at " + at +
                    " is unknown: UWB not used (evaluate with `liuw eval --align se3`)");
    cfg.uwb.enabled = false;
    cfg.topics.uwb_range.clear();
    cfg.topics.uwb_position.clear();
  }
  return notes;
}

}  // namespace liuw::apps
