// `liuw run BAG --config CFG --out DIR`: the odometry offline on a ROS1 bag, as fast as the CPU allows.
// Writes DIR/trajectory.tum, DIR/scans.csv, DIR/map.pcd and DIR/run_info.json; every trajectory and CSV row is
// flushed as it is computed, so a run that fails part-way keeps what it had computed.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "global_map.hpp"
#include "run_common.hpp"
#include "liuw/core/pipeline.hpp"
#include "liuw/eval/json_text.hpp"
#include "liuw/io/bag_reader.hpp"
#include "liuw/io/config_yaml.hpp"
#include "liuw/io/pointcloud2.hpp"
#include "liuw/io/read_ahead.hpp"
#include "liuw/io/writers.hpp"

namespace liuw::apps {
namespace {

namespace fs = std::filesystem;

struct RunOptions {
  std::string bag, config, out, label;
  bool no_uwb = false, no_wheel = false, quiet = false, no_map = false, no_read_ahead = false;
  int threads = -1;
};

const std::vector<std::string> kScanColumns = {
    "t", "mode", "x", "y", "z", "qx", "qy", "qz", "qw", "var_rx", "var_ry", "var_rz", "var_px", "var_py",
    "var_pz", "sigma_p_max", "sigma_r_max", "degen_x", "degen_y", "degen_z", "degenerate", "points_in",
    "points_used", "matched", "iterations", "converged", "uwb_ranges_used", "uwb_ranges_rejected",
    "uwb_positions_used", "uwb_positions_rejected", "wheel_used", "wheel_scale", "ms_preprocess", "ms_update",
    "ms_map", "ms_total", "event", "cov_rx_ry", "cov_rx_rz", "cov_rx_px", "cov_rx_py", "cov_rx_pz", "cov_ry_rz",
    "cov_ry_px", "cov_ry_py", "cov_ry_pz", "cov_rz_px", "cov_rz_py", "cov_rz_pz", "cov_px_py", "cov_px_pz",
    "cov_py_pz"};

std::vector<std::string> scan_row(const EpochResult& r) {
  using C = io::CsvWriter;
  std::ostringstream t;
  t << std::fixed << std::setprecision(6) << r.t;
  std::vector<std::string> row = {t.str(), to_string(r.mode), C::cell(r.p_G_I.x()), C::cell(r.p_G_I.y()), C::cell(r.p_G_I.z()),
          C::cell(r.q_G_I.x()), C::cell(r.q_G_I.y()), C::cell(r.q_G_I.z()), C::cell(r.q_G_I.w()),
          C::cell(r.pose_cov(0, 0)), C::cell(r.pose_cov(1, 1)), C::cell(r.pose_cov(2, 2)),
          C::cell(r.pose_cov(3, 3)), C::cell(r.pose_cov(4, 4)), C::cell(r.pose_cov(5, 5)),
          C::cell(r.sigma_p_max), C::cell(r.sigma_r_max), C::cell(r.degenerate_dir_p.x()),
          C::cell(r.degenerate_dir_p.y()), C::cell(r.degenerate_dir_p.z()), r.degenerate ? "1" : "0",
          std::to_string(r.points_in), std::to_string(r.points_used), std::to_string(r.matched),
          std::to_string(r.iterations), r.converged ? "1" : "0", std::to_string(r.uwb_ranges_used),
          std::to_string(r.uwb_ranges_rejected), std::to_string(r.uwb_positions_used),
          std::to_string(r.uwb_positions_rejected), std::to_string(r.wheel_used), C::cell(r.wheel_scale),
          C::cell(r.ms_preprocess), C::cell(r.ms_update), C::cell(r.ms_map), C::cell(r.ms_total), r.event};
  // The upper triangle of the pose covariance, off the diagonal (the variances are the var_* columns).
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) row.push_back(C::cell(r.pose_cov(i, j)));
  return row;
}

int run(const RunOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (!fs::exists(o.bag)) {
    std::cerr << "liuw run: error: bag file '" << o.bag << "' does not exist\n";
    return 1;
  }
  std::string cfg_path = o.config;
  if (cfg_path.empty()) cfg_path = bag_sibling(o.bag, "config.yaml");
  if (cfg_path.empty()) {
    std::cerr << "liuw run: error: no --config given and no config.yaml next to " << o.bag << "\n";
    return 1;
  }
  Config cfg;
  const auto overrides = [&o](Config& c) {
    if (o.no_uwb) c.uwb.enabled = false;
    if (o.no_wheel) c.wheel.enabled = false;
    if (o.threads >= 0) c.pipeline.threads = o.threads;
  };
  if (!load_run_config(cfg_path, "run", overrides, cfg)) return 1;

  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    std::cerr << "liuw run: error: cannot create output folder '" << o.out << "': " << ec.message() << "\n";
    return 1;
  }
  std::unique_ptr<io::BagReader> reader;
  try {
    reader = std::make_unique<io::BagReader>(o.bag, cfg.topics, cfg.lidar);
  } catch (const std::exception& e) {
    std::cerr << "liuw run: error: " << e.what() << "\n";
    return 1;
  }
  reader->on_warning = [&](const std::string& w) {
    if (!o.quiet) std::cerr << "\rliuw run: warning: " << w << "\n";
  };

  io::TumWriter tum((fs::path(o.out) / "trajectory.tum").string());
  io::CsvWriter csv((fs::path(o.out) / "scans.csv").string(), kScanColumns);
  GlobalMap gmap(cfg.map.output_resolution, o.no_map ? "" : (fs::path(o.out) / "map.pcd").string());
  std::vector<double> ms;
  size_t epochs = 0;
  std::map<std::string, int> mode_changes;
  std::string last_mode;
  std::vector<std::string> switches;

  Pipeline pipe(cfg);
  pipe.set_logger([&](LogLevel l, const std::string& m) {
    if (o.quiet && l < LogLevel::kWarn) return;
    if (l >= LogLevel::kInfo) std::cerr << "\rliuw run: " << (l >= LogLevel::kWarn ? "warning: " : "") << m << "\n";
  });
  pipe.on_epoch = [&](const EpochResult& r) {
    tum.write(r.t, r.p_G_I, r.q_G_I);
    csv.write_row(scan_row(r));
    if (r.has_lidar) ms.push_back(r.ms_total);
    if (!o.no_map && r.has_lidar) gmap.add(pipe.last_scan_G());
    const std::string m = to_string(r.mode);
    if (m != last_mode) {
      std::ostringstream s;
      s << std::fixed << std::setprecision(2) << "t=" << r.t << " -> " << m << " at (" << r.p_G_I.x() << ", "
        << r.p_G_I.y() << ", " << r.p_G_I.z() << ")";
      switches.push_back(s.str());
      last_mode = m;
    }
    ++epochs;
  };

  const bool tty = isatty(STDERR_FILENO) && !o.quiet;
  auto last_draw = std::chrono::steady_clock::now();
  io::BagVisitor vis = pipeline_visitor(pipe, [](auto&& feed) { feed(); });
  vis.on_progress = [&](double f) {
    if (!tty) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_draw < std::chrono::milliseconds(200) && f < 1.0) return;
    last_draw = now;
    const double el = std::chrono::duration<double>(now - wall0).count();
    const double eta = f > 1e-6 ? el * (1.0 - f) / f : 0.0;
    const int w = 30, n = static_cast<int>(f * w);
    std::fprintf(stderr, "\r[%s%s] %5.1f%%  %6.1f scans/s  ETA %4.0fs ", std::string(static_cast<size_t>(n), '#').c_str(),
                 std::string(static_cast<size_t>(w - n), '.').c_str(), 100.0 * f, static_cast<double>(epochs) / std::max(el, 1e-9), eta);
  };
  int rc = 0;
  io::BagSummary summary;
  try {
    // Read-ahead: the bag is read and decoded on a second thread (same messages, same order, same output).
    summary = o.no_read_ahead ? reader->read(vis) : io::read_ahead(*reader, vis);
    pipe.finish();
  } catch (const std::exception& e) {
    if (tty) std::fprintf(stderr, "\n");
    std::cerr << "liuw run: error: " << e.what() << " (results up to the failure are in " << o.out << ")\n";
    rc = 1;
  }
  if (tty) std::fprintf(stderr, "\n");
  if (!o.no_map) {
    try {
      gmap.finish();
    } catch (const std::exception& e) {
      std::cerr << "liuw run: error: " << e.what() << "\n";
      rc = 1;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double data_span = reader->duration();
  const double rtf = wall > 0 ? data_span / wall : 0.0;
  const double med = percentile(ms, 0.5), p99 = percentile(ms, 0.99);
  {
    std::ofstream js(fs::path(o.out) / "run_info.json");
    const std::string label = !o.label.empty() ? o.label
                              : (o.no_uwb && o.no_wheel) ? "w/o both"
                              : o.no_uwb                 ? "w/o UWB"
                              : o.no_wheel               ? "w/o wheel"
                                                         : "full";
    using eval::json_string;
    js << std::setprecision(10) << "{\n  \"label\": " << json_string(label)
       << ",\n  \"bag\": " << json_string(fs::absolute(o.bag).string())
       << ",\n  \"config\": " << json_string(fs::absolute(cfg_path).string())
       << ",\n  \"groundtruth\": " << json_string(bag_sibling(o.bag, "groundtruth.tum"))
       << ",\n  \"control_points\": " << json_string(bag_sibling(o.bag, "control_points.csv"))
       << ",\n  \"threshold_p\": " << cfg.degeneracy.threshold_p
       << ",\n  \"threshold_r\": " << cfg.degeneracy.threshold_r << ",\n  \"scans\": " << ms.size()
       << ",\n  \"epochs\": " << epochs << ",\n  \"median_ms\": " << med << ",\n  \"p99_ms\": " << p99
       << ",\n  \"realtime_factor\": " << rtf << ",\n  \"wall_s\": " << wall << ",\n  \"threads\": "
       << cfg.pipeline.threads << ",\n  \"completed\": " << (rc == 0 ? "true" : "false") << "\n}\n";
  }
  const auto c = pipe.counters();
  if (!o.quiet) {
    for (const auto& s : switches) std::cerr << "liuw run: mode " << s << "\n";
  }
  std::fprintf(stderr,
               "liuw run: %zu scans (%zu epochs) in %.1f s: real-time factor %.1fx, %.2f ms median, %.2f ms p99 per "
               "scan; dropped imu %zu scans %zu wheel %zu uwb %zu; output in %s\n",
               ms.size(), epochs, wall, rtf, med, p99, c.imu_dropped, c.scans_dropped, c.wheel_dropped, c.uwb_dropped,
               o.out.c_str());
  if (epochs == 0 && rc == 0) {
    std::cerr << "liuw run: error: no scan was processed (IMU never initialised or no LiDAR data)\n";
    rc = 1;
  }
  return rc;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<RunOptions>();
  auto* cmd = app.add_subcommand("run", "Run the odometry offline on a ROS1 bag");
  cmd->add_option("bag", opt->bag, "Input bag (ROS1)")->required();
  cmd->add_option("--config,-c", opt->config, "YAML config (default: config.yaml next to the bag)");
  cmd->add_option("--out,-o", opt->out, "Output folder")->required();
  cmd->add_flag("--no-uwb", opt->no_uwb, "Ablation: do not use UWB");
  cmd->add_flag("--no-wheel", opt->no_wheel, "Ablation: do not use the wheel odometer");
  cmd->add_option("--label", opt->label, "Label of this run in reports (default from the ablation flags)");
  cmd->add_option("--threads,-j", opt->threads, "Worker threads for per-point loops (0 = all cores)");
  cmd->add_flag("--quiet,-q", opt->quiet, "No progress bar and no info messages");
  cmd->add_flag("--no-map", opt->no_map, "Do not write map.pcd");
  cmd->add_flag("--no-read-ahead", opt->no_read_ahead,
               "Read and decode the bag on the odometry's thread (sequential) instead of a second thread");
  cmd->callback([opt, &exit_code]() { exit_code = run(*opt); });
}

}  // namespace liuw::apps
