// `liuw inspect`: what a bag holds and how liuw would read it, measured from its messages: every topic with type,
// count, rate and span; per cloud topic its fields, the time field liuw takes, unit, sweep spread, points per scan
// and whether points come in time order; per IMU the gravity magnitude at rest (m/s^2 or g) and the rest noise;
// the UWB anchor ids seen; the container (indexed, truncated, compression). starter_config() turns the findings
// into a config: one topic per role, every detected setting, comments for what only the user can give.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "liuw/io/pointcloud2.hpp"
#include "liuw/io/source.hpp"

namespace liuw::io {

struct InspectOptions {
  size_t max_clouds = 200;   ///< clouds decoded per topic, spread over the bag (every cloud is counted)
  double max_seconds = 0.0;  ///< > 0: read only the first seconds of the bag
};

/// Messages seen on one topic during the read.
struct TopicStats {
  TopicInfo info;                      ///< as the container lists it
  size_t seen = 0;                     ///< messages read
  double t_first = 0.0, t_last = 0.0;  ///< bag times [s] of the first and last message read
  double rate_hz = 0.0;                ///< (seen - 1) / (t_last - t_first)
  std::string note;                    ///< for types liuw does not read: what they are (packets, 2D scans, ...)
};

struct CloudStats {
  std::string topic, type;
  bool livox = false;
  std::string fields;  ///< "x:float32@0 y:float32@4 ..." (Livox: the point type's fields)
  uint32_t point_step = 0;
  bool big_endian = false;
  std::string frame_id;
  TimeFieldInfo time;            ///< the per-point time liuw takes (present = false: none)
  bool time_constant = false;    ///< the time field holds one value per cloud (liuw needs time_policy: uniform)
  std::string livox_definition;  ///< "the bag's" or "built in"
  bool livox_timebase_on_header_clock = true;
  size_t decoded = 0, failed = 0;  ///< clouds decoded with time_policy require, and those that failed
  std::string first_error;
  double points_median = 0, points_min = 0, points_max = 0;  ///< finite points per cloud
  double sweep_median = 0, sweep_min = 0, sweep_max = 0;     ///< t_end - t_start [s]
  double period = 0;                                         ///< median time between clouds [s]
  size_t ordered = 0;                                        ///< decoded clouds whose point times never decrease
  double backward_median = 0;  ///< per cloud, the number of points earlier than the point before them
  std::string stamp_at;        ///< where header.stamp lies in the sweep: "start", "end", "middle", "before", "after"
};

struct ImuStats {
  std::string topic;
  size_t samples = 0, failed = 0;
  double rate_hz = 0.0;
  size_t backwards = 0;     ///< stamps not after the one before
  double max_gap = 0.0;     ///< [s]
  bool rest_found = false;  ///< a still window was found (else the stillest window is used)
  double rest_t0 = 0.0, rest_t1 = 0.0;
  double gravity = 0.0;             ///< mean |accel| over the rest window, in the IMU's own unit
  std::string unit;                 ///< "m/s^2", "g" or "unknown"
  double gyro_std[3] = {0, 0, 0};   ///< [rad/s] over the rest window
  double gyro_mean[3] = {0, 0, 0};  ///< [rad/s] (the gyro bias at rest)
  double gyro_density = 0.0;        ///< mean of the three stds / sqrt(rate) [rad/s/sqrt(Hz)]
  double accel_std = 0.0;           ///< std of |accel| over the rest window, in m/s^2
  double accel_density = 0.0;       ///< [m/s^2/sqrt(Hz)]
};

struct UwbRangeStats {
  std::string topic;
  size_t ranges = 0, failed = 0;
  std::map<int, size_t> anchors;  ///< anchor id -> ranges
  std::string first_error;
  double min_range = 0, max_range = 0;
  double rate_hz = 0;
};

struct WheelStats {
  std::string topic, type;
  size_t samples = 0, failed = 0;
  double rate_hz = 0;
  double max_speed = 0;  ///< max |v_W.x| [m/s]
};

struct Inspection {
  SourceInfo source;
  std::vector<TopicStats> topics;
  std::vector<CloudStats> clouds;
  std::vector<ImuStats> imus;
  std::vector<UwbRangeStats> uwb_ranges;
  std::vector<WheelStats> wheels;
  std::vector<std::string> uwb_positions;  ///< geometry_msgs/PointStamped topics
  std::string read_error;                  ///< the read ended early with this error; the figures cover what was read
  std::vector<std::string> warnings;
  double seconds_read = 0.0;  ///< bag time covered
};

/// Reads `path` (any container open_source() accepts) and measures it; BagError when it cannot be opened.
Inspection inspect_bag(const std::string& path, const InspectOptions& options = {});

/// The report as text, one section per topic kind (what `liuw inspect` prints).
std::string format_inspection(const Inspection& inspection);

/// A starter config for the bag: topics per role, detected settings (time policy, scan period, sensors present;
/// imu.accel_scale when the accelerometer reports in g and the config knows the key), and comments for what the
/// user must give (extrinsics, start pose, anchors, noise from the datasheets; the rest noise measured here is a
/// comment, not a setting). `chosen` receives one line per role ("lidar: /points (of 2 cloud topics)").
std::string starter_config(const Inspection& inspection, std::vector<std::string>* chosen = nullptr);

}  // namespace liuw::io
