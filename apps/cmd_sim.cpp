// `liuw sim [SCENARIO] --out DIR [--format ros1|mcap|db3] [--compression zstd|lz4|none] [--lidar-msg
// pointcloud2|livox]`: simulates a shipped scenario or a scenario file into a bag (ROS1, MCAP or rosbag2 sqlite3) with
// ground truth.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "liuw/io/source.hpp"
#include "liuw/sim/scenario.hpp"
#include "liuw/sim/simulator.hpp"

namespace liuw::apps {

namespace {

struct SimArgs {
  std::string scenario = "default";
  std::string out;
  std::optional<uint64_t> seed;
  double duration = 0.0;
  int threads = 2;
  bool list = false;
  bool quiet = false;
  std::string format;  ///< "" = ros1, or mcap in a build without ROS1
  std::string compression = "zstd";
  std::string lidar_msg = "pointcloud2";
};

std::string exe_path() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

int run_sim(const SimArgs& a) {
  if (a.list) {
    for (const std::string& n : sim::list_scenarios(exe_path())) std::cout << n << "\n";
    return 0;
  }
  if (a.out.empty()) {
    std::cerr << "liuw sim: --out DIR is required\n";
    return 2;
  }
  const std::string path = sim::resolve_scenario(a.scenario, exe_path());
  sim::Scenario sc = sim::load_scenario(path);
  if (a.seed) sc.seed = *a.seed;
  if (a.duration > 0.0) sc.duration = sc.duration > 0.0 ? std::min(sc.duration, a.duration) : a.duration;
  sim::SimOptions opt;
  opt.out_dir = a.out;
  opt.threads = a.threads;
  const std::string format = !a.format.empty() ? a.format : io::ros1_supported() ? "ros1" : "mcap";
  opt.format = io::parse_bag_format(format);
  opt.compression = io::parse_mcap_compression(a.compression);
  opt.livox = a.lidar_msg == "livox";
  if (opt.format == io::BagFormat::kRos1 && !io::ros1_supported()) {
    std::cerr << "liuw sim: error: --format ros1 needs a liuw built with ROS1 (this one has -DLIUW_BUILD_ROS=OFF); "
                 "use --format mcap or db3\n";
    return 2;
  }
  if (!a.quiet) {
    std::cerr << "liuw sim: scenario " << sc.name << " (" << path << "), seed " << sc.seed << ", " << format
              << (opt.format == io::BagFormat::kMcap ? " (" + a.compression + " chunks)" : std::string())
              << (opt.livox ? ", Livox CustomMsg" : "") << "\n";
    opt.on_progress = [](double f) {
      std::fprintf(stderr, "\r  %5.1f %%", 100.0 * f);
      std::fflush(stderr);
    };
  }
  const sim::SimResult r = sim::simulate(sc, opt);
  if (!a.quiet) std::fprintf(stderr, "\r  100.0 %%\n");
  std::error_code ec;
  uintmax_t bytes = 0;
  if (std::filesystem::is_directory(r.bag_path, ec)) {
    for (const auto& e : std::filesystem::directory_iterator(r.bag_path, ec)) bytes += e.file_size(ec);
  } else {
    bytes = std::filesystem::file_size(r.bag_path, ec);
  }
  std::printf(
      "liuw sim: %s: %.1f s of data, %.1f m driven, %zu scans (%zu points), %zu IMU, %zu odom, "
      "%zu UWB ranges, %zu UWB positions\n",
      r.bag_path.c_str(), r.data_duration, r.travel, r.scans, r.points, r.imu, r.wheel, r.uwb_ranges, r.uwb_positions);
  std::printf("liuw sim: bag %.2f GB; generated in %.1f s (%d LiDAR threads)\n", static_cast<double>(bytes) / 1e9,
              r.wall_seconds, a.threads);
  return 0;
}

}  // namespace

void add_sim_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SimArgs>();
  auto* cmd = app.add_subcommand(
      "sim", "Simulate a coal-mine tunnel drive into a bag (ROS1, MCAP or rosbag2) with ground truth");
  cmd->add_option("scenario", args->scenario, "shipped scenario name or scenario YAML file (default: default)");
  cmd->add_option("--out,-o", args->out,
                  "output folder (data.bag / data.mcap / data/, groundtruth.tum, control_points.csv, config.yaml)");
  cmd->add_option("--format", args->format,
                  "bag container: ros1 (data.bag; the default with ROS1), mcap (data.mcap; ROS 2 messages, CDR) or "
                  "db3 (rosbag2 folder data/ with metadata.yaml and data_0.db3)")
      ->check(CLI::IsMember({"ros1", "mcap", "db3"}));
  cmd->add_option("--compression", args->compression, "MCAP chunk compression")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  cmd->add_option(
         "--lidar-msg", args->lidar_msg,
         "LiDAR message: pointcloud2 (the scenario's driver layout) or livox (Livox CustomMsg on /livox/lidar: "
         "livox_ros_driver in ROS1, livox_ros_driver2 in ROS 2)")
      ->check(CLI::IsMember({"pointcloud2", "livox"}))
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "override the scenario's random seed");
  cmd->add_option("--duration", args->duration, "cut the data after S seconds")->check(CLI::PositiveNumber);
  cmd->add_option("--threads", args->threads, "LiDAR worker threads (results do not depend on it)")
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--list", args->list, "list the shipped scenarios");
  cmd->add_flag("--quiet,-q", args->quiet, "no progress output");
  cmd->callback([args, &exit_code]() {
    try {
      exit_code = run_sim(*args);
    } catch (const std::exception& e) {
      std::cerr << "liuw sim: error: " << e.what() << "\n";
      exit_code = 1;
    }
  });
}

}  // namespace liuw::apps
