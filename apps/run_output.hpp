// The folder one odometry run leaves, written the same way by `liuw run` and by liuw_node:
//   trajectory.tum  the IMU pose in G at every epoch (TUM: absolute stamps)
//   scans.csv       one row per epoch (scan_columns()): absolute time t, t_rel = t - t0, mode, pose,
//                   covariance, degeneracy, counts, timing, event, the wheel's NHC innovation monitor
//   map.pcd         the global map (GlobalMap), binary PCD, x y z float32; its points stream to map.pcd.part as
//                   they come (removed when the run's output is closed after a save)
//   run_info.json   what ran on what, the time origin t0 and window, timing, and whether the run completed
// trajectory.tum and scans.csv are appended and flushed at every epoch. map.pcd and run_info.json are rewritten
// whole by save(), through a temporary file and a rename: a process killed at any moment leaves the last
// complete version of each, never a torn one.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "global_map.hpp"
#include "liuw/core/pipeline.hpp"
#include "liuw/io/writers.hpp"

namespace liuw::apps {

/// run_info.json's description of the run (the statistics are RunOutput's own).
struct RunDescription {
  std::string label;              ///< "full", "w/o UWB", ... (liuw run), "live" (liuw_node)
  std::string source = "bag";     ///< "bag": liuw run; "ros": liuw_node on live topics
  std::string bag;                ///< absolute path of the bag ("" for the node)
  std::string config;             ///< absolute path of the config
  std::string groundtruth;        ///< groundtruth.tum next to the bag ("" when none)
  std::string control_points;     ///< control_points.csv next to the bag ("" when none)
  double threshold_p = 0.0, threshold_r = 0.0;  ///< degeneracy thresholds, for the report
  int threads = 1;
  /// Absolute time of the first message [s] (the bag's first message; the node's first received message):
  /// every relative time (t_rel, logs, figures) is t - t0. NaN until known (set_t0).
  double t0 = std::numeric_limits<double>::quiet_NaN();
  double start = 0.0;             ///< window start [s after t0] (liuw run --start)
  double duration = 0.0;          ///< window length [s] (liuw run --duration); 0: to the end of the data
  std::string frame = "G";        ///< "G": poses in the global frame; "local": started without a surveyed pose
};

/// A mode switch, for the log lines of `liuw run` and the node.
struct ModeChange {
  double t = 0.0;  ///< absolute epoch time [s]
  Mode mode = Mode::kInit;
  Eigen::Vector3d p_G_I = Eigen::Vector3d::Zero();
};

/// run_info.json's frame for a run with this config: "G" when the start pose is surveyed (init.p_G_I) or UWB
/// anchors tie the run to G, else "local" (the origin and heading at the start).
std::string frame_of(const Config& config);

/// The header of scans.csv.
const std::vector<std::string>& scan_columns();

class RunOutput {
 public:
  /// Creates `dir` (and parents) and truncates trajectory.tum and scans.csv there. Throws io::FileError naming the
  /// folder or file. `map_resolution` [m]: the cell of map.pcd; `write_map` false: no map.pcd.
  RunOutput(const std::string& dir, RunDescription description, double map_resolution, bool write_map);

  /// The time origin, when it is only known after construction (the node's first message).
  void set_t0(double t0) { description_.t0 = t0; }
  double t0() const { return description_.t0; }

  /// Appends the epoch to trajectory.tum and scans.csv (flushed) and `scan_G` (its registered scan in G, empty
  /// for epochs without LiDAR) to the map. Returns true when the mode changed with this epoch.
  bool add(const EpochResult& result, const std::vector<Eigen::Vector3f>& scan_G);

  /// Rewrites map.pcd and run_info.json (temporary file + rename). `wall_s`: wall time since the start, `data_s`:
  /// seconds of data read (their ratio is the real-time factor), `completed`: the run ended normally.
  void save(double wall_s, double data_s, bool completed);

  const std::string& dir() const { return dir_; }
  std::size_t epochs() const { return epochs_; }
  std::size_t scans() const { return ms_.size(); }
  std::size_t map_points() const { return map_.size(); }
  double t_first() const { return t_first_; }   ///< absolute time of the first epoch (NaN before)
  double t_last() const { return t_last_; }     ///< absolute time of the last epoch (NaN before)
  double median_ms() const;                     ///< pipeline time per LiDAR epoch
  double p99_ms() const;
  const std::vector<ModeChange>& mode_changes() const { return changes_; }

 private:
  std::string dir_;
  RunDescription description_;
  bool write_map_;
  io::TumWriter tum_;
  io::CsvWriter csv_;
  GlobalMap map_;
  std::vector<double> ms_;
  std::vector<ModeChange> changes_;
  std::size_t epochs_ = 0;
  double t_first_ = std::numeric_limits<double>::quiet_NaN(), t_last_ = std::numeric_limits<double>::quiet_NaN();
};

/// t - t0 with `decimals` decimals, for log lines ("t = 12.34 s"); the absolute t (6 decimals) when t0 is NaN.
std::string rel_time(double t, double t0, int decimals = 2);

}  // namespace liuw::apps
