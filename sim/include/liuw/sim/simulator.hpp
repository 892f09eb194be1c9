// Runs a scenario end to end: the trajectory, the world, every sensor, and writes the bag (time-ordered:
// DIR/data.bag as ROS1, DIR/data.mcap as MCAP or the rosbag2 folder DIR/data; SimOptions::format),
// DIR/groundtruth.tum (IMU pose in G at the IMU rate), DIR/control_points.csv (scenario.control_points total-station
// points of the IMU position along the drive), DIR/uwb_ranges_truth.csv (every UWB range with its zone, true range
// and NLOS flag), DIR/config.yaml (for `liuw run`) and DIR/scan_stats.csv (what each sweep's points hit: plain
// roadway, bend, end walls, structure).
#pragma once

#include <functional>
#include <string>

#include "liuw/core/config.hpp"
#include "liuw/io/sensor_writer.hpp"
#include "liuw/sim/scenario.hpp"

namespace liuw::sim {

struct SimOptions {
  std::string out_dir;
  int threads = 2;                      ///< LiDAR worker threads (results do not depend on it)
  bool write_config = true;             ///< DIR/config.yaml through liuw::io::save_config
  io::BagFormat format = io::BagFormat::kRos1;               ///< container of the bag
  io::McapCompression compression = io::McapCompression::kZstd;  ///< MCAP chunks
  bool livox = false;  ///< LiDAR as Livox CustomMsg on /livox/lidar instead of the scenario's PointCloud2 layout
  std::function<void(double fraction)> on_progress;  ///< called now and then from the writing thread
};

struct SimResult {
  double data_duration = 0.0;  ///< [s]
  double travel = 0.0;         ///< distance driven within the data [m]
  size_t scans = 0, points = 0, imu = 0, wheel = 0, uwb_ranges = 0, uwb_positions = 0;
  double wall_seconds = 0.0;   ///< generation time
  std::string bag_path;  ///< the .bag or .mcap file, or the rosbag2 folder
};

/// The liuw configuration that processes the scenario's bag: topics, true extrinsics, start pose, anchors, noise.
Config make_config(const Scenario& scenario);
/// The same for the bag written with `options` (the LiDAR topic of a Livox bag).
Config make_config(const Scenario& scenario, const SimOptions& options);

/// Simulates and writes everything into options.out_dir (created if needed). Throws ScenarioError on a bad
/// scenario and std::runtime_error (naming the file) when an output cannot be written.
SimResult simulate(const Scenario& scenario, const SimOptions& options);

}  // namespace liuw::sim
