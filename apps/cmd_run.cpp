// `liuw run BAG --config CFG --out DIR`: the odometry offline on a bag (ROS1, MCAP, rosbag2), as fast as the CPU
// allows. Writes DIR/trajectory.tum, DIR/scans.csv, DIR/map.pcd and DIR/run_info.json (apps/run_output.hpp);
// every trajectory and CSV row is flushed as it is computed, so a run that fails part-way keeps what it had
// computed. `--start S --duration D` processes part of the bag (apps/run_window.hpp), on every container. Times
// in the log are seconds after the bag's first message (t0, printed once in full).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "progress.hpp"
#include "run_common.hpp"
#include "run_output.hpp"
#include "run_window.hpp"
#include "liuw/core/pipeline.hpp"
#include "liuw/io/source.hpp"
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
  RunWindow window;
};

std::string default_label(const RunOptions& o) {
  if (!o.label.empty()) return o.label;
  if (o.no_uwb && o.no_wheel) return "w/o both";
  if (o.no_uwb) return "w/o UWB";
  if (o.no_wheel) return "w/o wheel";
  return "full";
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
  TopicsConfig all_topics;  // before the ablations clear some: the rest check reads the wheel regardless
  const auto overrides = [&o, &all_topics](Config& c) {
    all_topics = c.topics;
    if (o.no_uwb) c.uwb.enabled = false;
    if (o.no_wheel) c.wheel.enabled = false;
    if (o.threads >= 0) c.pipeline.threads = o.threads;
  };
  if (!load_run_config(cfg_path, "run", overrides, cfg)) return 1;

  std::unique_ptr<io::Source> reader;
  try {
    reader = io::open_source(o.bag, cfg.topics, cfg.lidar);
  } catch (const std::exception& e) {
    std::cerr << "liuw run: error: " << e.what() << "\n";
    return 1;
  }
  const double t0 = reader->t_begin();
  try {
    const std::string bad = check_window(o.bag, cfg, all_topics, t0, reader->t_end(), o.window);
    if (!bad.empty()) {
      std::cerr << "liuw run: error: " << bad << "\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "liuw run: error: " << e.what() << "\n";
    return 1;
  }
  for (const std::string& note : adapt_config_to_window(cfg, o.window)) {
    if (!o.quiet) std::cerr << "liuw run: note: " << note << "\n";
  }

  RunDescription description;
  description.label = default_label(o);
  description.bag = fs::absolute(o.bag).string();
  description.config = fs::absolute(cfg_path).string();
  description.groundtruth = bag_sibling(o.bag, "groundtruth.tum");
  description.control_points = bag_sibling(o.bag, "control_points.csv");
  description.threshold_p = cfg.degeneracy.threshold_p;
  description.threshold_r = cfg.degeneracy.threshold_r;
  description.threads = cfg.pipeline.threads;
  description.t0 = t0;
  description.start = o.window.start;
  description.duration = o.window.duration;
  description.frame = frame_of(cfg);
  std::unique_ptr<RunOutput> output;
  try {
    output = std::make_unique<RunOutput>(o.out, description, cfg.map.output_resolution, !o.no_map);
  } catch (const std::exception& e) {
    std::cerr << "liuw run: error: " << e.what() << "\n";
    return 1;
  }
  const double data_end = o.window.duration > 0.0 ? std::min(reader->t_end(), t0 + o.window.start + o.window.duration)
                                                  : reader->t_end();
  const double data_span = data_end - (t0 + o.window.start);
  Progress progress(stderr, isatty(STDERR_FILENO) != 0, !o.quiet, "liuw run", data_span, wall0);
  if (!o.quiet) {
    char line[256];
    std::snprintf(line, sizeof line, "liuw run: %s: t0 = %.9f (first message); times below are seconds after t0",
                  o.bag.c_str(), t0);
    progress.message(line);
    if (o.window.start > 0.0 || o.window.duration > 0.0) {
      std::snprintf(line, sizeof line, "liuw run: window %.3f .. %.3f s", o.window.start, data_end - t0);
      progress.message(line);
    }
  }
  reader->on_warning = [&](const std::string& w) {
    if (!o.quiet) progress.message("liuw run: warning: " + w);
  };

  Pipeline pipe(cfg);
  pipe.set_logger([&](LogLevel l, const std::string& m) {
    if (o.quiet && l < LogLevel::kWarn) return;
    if (l >= LogLevel::kInfo) progress.message("liuw run: " + std::string(l >= LogLevel::kWarn ? "warning: " : "") + m);
  });
  pipe.on_epoch = [&](const EpochResult& r) { output->add(r, pipe.last_scan_G()); };

  io::BagVisitor vis = pipeline_visitor(pipe, [](auto&& feed) { feed(); });
  vis.on_progress = [&](double f) { progress.update(f, output->scans()); };
  if (o.window.start > 0.0 || o.window.duration > 0.0) {
    vis.t_from = t0 + o.window.start;
    vis.t_to = data_end;
  }
  int rc = 0;
  io::BagSummary summary;
  try {
    // Read-ahead: the bag is read and decoded on a second thread (same messages, same order, same output).
    summary = o.no_read_ahead ? reader->read(vis) : io::read_ahead(*reader, vis);
    pipe.finish();
  } catch (const std::exception& e) {
    progress.finish();
    std::cerr << "liuw run: error: " << e.what() << " (results up to the failure are in " << o.out << ")\n";
    rc = 1;
  }
  progress.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  try {
    output->save(wall, data_span, rc == 0);
  } catch (const std::exception& e) {
    std::cerr << "liuw run: error: " << e.what() << "\n";
    rc = 1;
  }
  const auto c = pipe.counters();
  if (!o.quiet) {
    for (const ModeChange& m : output->mode_changes()) {
      std::fprintf(stderr, "liuw run: mode %s from t = %s s at (%.2f, %.2f, %.2f)\n", to_string(m.mode),
                   rel_time(m.t, t0).c_str(), m.p_G_I.x(), m.p_G_I.y(), m.p_G_I.z());
    }
  }
  const double rtf = wall > 0 ? data_span / wall : 0.0;
  std::fprintf(stderr,
               "liuw run: %zu scans (%zu epochs) in %.1f s: real-time factor %.1fx, %.2f ms median, %.2f ms p99 per "
               "scan; dropped imu %zu scans %zu wheel %zu uwb %zu; output in %s\n",
               output->scans(), output->epochs(), wall, rtf, output->median_ms(), output->p99_ms(), c.imu_dropped,
               c.scans_dropped, c.wheel_dropped, c.uwb_dropped, o.out.c_str());
  if (c.clock_jumps > 0) {
    std::fprintf(stderr, "liuw run: %zu clock jump(s) back found and re-based (see the warnings above; pipeline.clock_jump)\n",
                 c.clock_jumps);
  }
  if (output->epochs() == 0 && rc == 0) {
    std::cerr << "liuw run: error: no scan was processed (IMU never initialised or no LiDAR data)\n";
    rc = 1;
  }
  return rc;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<RunOptions>();
  auto* cmd = app.add_subcommand("run", "Run the odometry offline on a bag (ROS1, ROS 2 / rosbag2, MCAP)");
  cmd->add_option("bag", opt->bag, "Input bag: ROS1 .bag, .mcap, rosbag2 folder or .db3")->required();
  cmd->add_option("--config,-c", opt->config, "YAML config (default: config.yaml next to the bag)");
  cmd->add_option("--out,-o", opt->out, "Output folder")->required();
  cmd->add_flag("--no-uwb", opt->no_uwb, "Ablation: do not use UWB");
  cmd->add_flag("--no-wheel", opt->no_wheel, "Ablation: do not use the wheel odometer");
  cmd->add_option("--label", opt->label, "Label of this run in reports (default from the ablation flags)");
  cmd->add_option("--threads,-j", opt->threads, "Worker threads for per-point loops (0 = all cores)");
  cmd->add_option("--start,-s", opt->window.start,
                  "Start S seconds after the bag's first message (the robot must be at rest there)");
  cmd->add_option("--duration,-u", opt->window.duration, "Process only D seconds from the start (default: to the end)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--quiet,-q", opt->quiet, "No progress bar and no info messages");
  cmd->add_flag("--no-map", opt->no_map, "Do not write map.pcd");
  cmd->add_flag("--no-read-ahead", opt->no_read_ahead,
                "Read and decode the bag on the odometry's thread (sequential) instead of a second thread");
  cmd->callback([opt, &exit_code]() { exit_code = run(*opt); });
}

}  // namespace liuw::apps
