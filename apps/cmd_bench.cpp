// `liuw bench BAG [--config CFG] [--threads 1,2] [--out DIR] [--json]`: the end-to-end speed of the odometry on
// a bag, once per thread count, each in a fresh process (so that peak memory is that run's own): the command
// re-executes itself (/proc/self/exe) with the hidden `--single-run N`, which runs the pipeline exactly as
// `liuw run` does but writes nothing, and prints one flat JSON object that the parent collects.
//
// Figures per thread count: scans; median / p90 / p99 / max of EpochResult::ms_total and of its stages
// (ms_preprocess = preprocess + deskew, ms_update, ms_map); points per scan in and after downsampling; peak
// memory (getrusage ru_maxrss) and the resident set at the end (/proc/self/status VmRSS); wall time and the
// real-time factor (bag duration / wall). Reading and decoding the bag count in the wall time, not in ms/scan.
// docs/benchmarks.md explains every figure.
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "run_common.hpp"
#include "liuw/core/pipeline.hpp"
#include "liuw/eval/json_text.hpp"
#include "liuw/io/source.hpp"
#include "liuw/io/config_yaml.hpp"

namespace liuw::apps {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kTimingNote =
    "ms/scan is EpochResult::ms_total: preprocess + deskew (ms_preprocess), the iterated update (ms_update) and "
    "map insertion (ms_map), and the rest (IMU propagation to the scan end, degeneracy, mode switch). "
    "Reading and decoding the bag are not in it; they count in the wall time and so in "
    "the real-time factor (bag duration / wall).";

struct BenchOptions {
  std::string bag, config, out;
  std::vector<int> threads{1, 2};
  bool json = false;
  int single_run = -1;  // hidden: run once with this thread count and print the JSON of that run
};

/// One run's figures as an ordered list of named numbers (printed as one flat JSON object).
using Figures = std::vector<std::pair<std::string, double>>;

void add_distribution(Figures& f, const std::string& name, const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  f.emplace_back(name + "_median", percentile(v, 0.5));
  f.emplace_back(name + "_p90", percentile(v, 0.9));
  f.emplace_back(name + "_p99", percentile(v, 0.99));
  f.emplace_back(name + "_max", v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()));
  f.emplace_back(name + "_mean", v.empty() ? 0.0 : sum / static_cast<double>(v.size()));
}

/// A "VmXXX:   1234 kB" line of /proc/self/status, in MiB (0 if absent).
double proc_status_mib(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.compare(0, key.size() + 1, key + ":") != 0) continue;
    return std::strtod(line.c_str() + key.size() + 1, nullptr) / 1024.0;
  }
  return 0.0;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.compare(0, 10, "model name") != 0) continue;
    const size_t c = line.find(':');
    return c == std::string::npos ? std::string() : line.substr(line.find_first_not_of(" \t", c + 1));
  }
  return "unknown";
}

std::string to_json(const Figures& f, const std::string& indent) {
  std::ostringstream js;
  js << std::setprecision(10) << "{";
  for (size_t i = 0; i < f.size(); ++i)
    js << (i ? "," : "") << "\n" << indent << "  \"" << f[i].first << "\": " << f[i].second;
  js << "\n" << indent << "}";
  return js.str();
}

/// Reads back the flat JSON object written by to_json.
std::map<std::string, double> parse_figures(const std::string& js) {
  std::map<std::string, double> out;
  size_t pos = 0;
  while ((pos = js.find('"', pos)) != std::string::npos) {
    const size_t end = js.find('"', pos + 1);
    if (end == std::string::npos) break;
    const size_t colon = js.find(':', end);
    if (colon == std::string::npos) break;
    out[js.substr(pos + 1, end - pos - 1)] = std::strtod(js.c_str() + colon + 1, nullptr);
    pos = js.find_first_of(",}", colon);
    if (pos == std::string::npos) break;
  }
  return out;
}

/// The hidden --single-run: the pipeline on the whole bag with `threads`, nothing written; JSON on stdout.
int single_run(const BenchOptions& o, const std::string& cfg_path) {
  const auto wall0 = Clock::now();
  Config cfg;
  if (!load_run_config(cfg_path, "bench", [&o](Config& c) { c.pipeline.threads = o.single_run; }, cfg)) return 1;
  std::unique_ptr<io::Source> reader;
  try {
    reader = io::open_source(o.bag, cfg.topics, cfg.lidar);
  } catch (const std::exception& e) {
    std::cerr << "liuw bench: error: " << e.what() << "\n";
    return 1;
  }
  size_t warnings = 0;
  reader->on_warning = [&](const std::string&) { ++warnings; };

  std::vector<double> total, pre, upd, map, other, pin, pused, matched, iters;
  size_t epochs = 0;
  Eigen::Vector3d p_end = Eigen::Vector3d::Zero();
  Pipeline pipe(cfg);
  pipe.set_logger([](LogLevel l, const std::string& m) {
    if (l >= LogLevel::kWarn) std::cerr << "liuw bench: " << (l == LogLevel::kWarn ? "warning: " : "error: ") << m << "\n";
  });
  pipe.on_epoch = [&](const EpochResult& r) {
    ++epochs;
    p_end = r.p_G_I;
    if (!r.has_lidar) return;
    total.push_back(r.ms_total);
    pre.push_back(r.ms_preprocess);
    upd.push_back(r.ms_update);
    map.push_back(r.ms_map);
    other.push_back(r.ms_total - r.ms_preprocess - r.ms_update - r.ms_map);
    pin.push_back(static_cast<double>(r.points_in));
    pused.push_back(static_cast<double>(r.points_used));
    matched.push_back(static_cast<double>(r.matched));
    iters.push_back(r.iterations);
  };
  // Time spent inside the pipeline (feed_* and finish), to split the wall time from reading and decoding; and
  // the process CPU time spent there (all threads), which a loaded machine inflates far less than wall time.
  Clock::duration in_pipe{0};
  double cpu_pipe = 0.0;
  auto cpu_now = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  auto timed = [&](auto&& f) {
    const auto t0 = Clock::now();
    const double c0 = cpu_now();
    f();
    cpu_pipe += cpu_now() - c0;
    in_pipe += Clock::now() - t0;
  };
  io::BagVisitor vis = pipeline_visitor(pipe, timed);
  bool completed = true;
  try {
    reader->read(vis);
    timed([&] { pipe.finish(); });
  } catch (const std::exception& e) {
    std::cerr << "liuw bench: error: " << e.what() << " (figures cover the scans before the failure)\n";
    completed = false;
  }
  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  const double pipe_s = std::chrono::duration<double>(in_pipe).count();
  const double duration = reader->duration();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);

  Figures f;
  f.emplace_back("threads", o.single_run);
  f.emplace_back("scans", static_cast<double>(total.size()));
  f.emplace_back("epochs", static_cast<double>(epochs));
  add_distribution(f, "ms_total", total);
  add_distribution(f, "ms_preprocess", pre);
  add_distribution(f, "ms_update", upd);
  add_distribution(f, "ms_map", map);
  add_distribution(f, "ms_other", other);
  f.emplace_back("points_in_median", percentile(pin, 0.5));
  f.emplace_back("points_used_median", percentile(pused, 0.5));
  f.emplace_back("points_used_max", pused.empty() ? 0.0 : *std::max_element(pused.begin(), pused.end()));
  f.emplace_back("matched_median", percentile(matched, 0.5));
  double it_sum = 0.0;
  for (double v : iters) it_sum += v;
  f.emplace_back("iterations_mean", iters.empty() ? 0.0 : it_sum / static_cast<double>(iters.size()));
  f.emplace_back("peak_rss_mib", static_cast<double>(ru.ru_maxrss) / 1024.0);  // ru_maxrss is in KiB on Linux
  f.emplace_back("end_rss_mib", proc_status_mib("VmRSS"));
  f.emplace_back("wall_s", wall);
  f.emplace_back("pipeline_s", pipe_s);
  f.emplace_back("read_decode_s", wall - pipe_s);
  f.emplace_back("pipeline_cpu_s", cpu_pipe);
  f.emplace_back("pipeline_cpu_ms_per_scan", total.empty() ? 0.0 : 1e3 * cpu_pipe / static_cast<double>(total.size()));
  f.emplace_back("cpu_user_s", static_cast<double>(ru.ru_utime.tv_sec) + 1e-6 * static_cast<double>(ru.ru_utime.tv_usec));
  f.emplace_back("bag_duration_s", duration);
  f.emplace_back("realtime_factor", wall > 0.0 ? duration / wall : 0.0);
  f.emplace_back("final_x", p_end.x());
  f.emplace_back("final_y", p_end.y());
  f.emplace_back("final_z", p_end.z());
  f.emplace_back("decode_warnings", static_cast<double>(warnings));
  f.emplace_back("completed", completed ? 1.0 : 0.0);
  std::cout << to_json(f, "") << std::endl;
  return completed && !total.empty() ? 0 : 1;
}

/// Runs `exe bench BAG --config CFG --single-run N` in a fresh process and returns its stdout.
bool run_child(const std::string& exe, const BenchOptions& o, const std::string& cfg_path, int threads,
               std::string& out) {
  const std::vector<std::string> args = {exe, "bench", o.bag, "--config", cfg_path, "--single-run",
                                         std::to_string(threads)};
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int fd[2];
  if (pipe(fd) != 0) return false;
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    dup2(fd[1], STDOUT_FILENO);
    close(fd[0]);
    close(fd[1]);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  close(fd[1]);
  char buf[4096];
  ssize_t n;
  while ((n = read(fd[0], buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR))
    if (n > 0) out.append(buf, static_cast<size_t>(n));
  close(fd[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

std::string fmt(double v, int prec) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(prec) << v;
  return s.str();
}

std::string table(const BenchOptions& o, const std::string& cfg_path, const std::vector<std::map<std::string, double>>& runs,
                  int nproc, const std::string& cpu) {
  std::ostringstream t;
  const double dur = runs.empty() ? 0.0 : runs.front().at("bag_duration_s");
  t << "liuw bench: " << o.bag << " (" << fmt(dur, 1) << " s of data), config " << cfg_path << "\n"
    << "machine: " << nproc << " cores, " << cpu << "\n"
    << "note: " << kTimingNote << "\n\n";
  auto get = [](const std::map<std::string, double>& r, const std::string& k) {
    auto it = r.find(k);
    return it == r.end() ? 0.0 : it->second;
  };
  struct Row {
    std::string label, key;
    int prec;
  };
  const std::vector<Row> rows = {
      {"scans", "scans", 0},
      {"ms/scan median", "ms_total_median", 2},
      {"ms/scan p90", "ms_total_p90", 2},
      {"ms/scan p99", "ms_total_p99", 2},
      {"ms/scan max", "ms_total_max", 2},
      {"ms/scan mean", "ms_total_mean", 2},
      {"  preprocess+deskew mean", "ms_preprocess_mean", 2},
      {"  preprocess+deskew median", "ms_preprocess_median", 2},
      {"  preprocess+deskew p99", "ms_preprocess_p99", 2},
      {"  update mean", "ms_update_mean", 2},
      {"  update median", "ms_update_median", 2},
      {"  update p99", "ms_update_p99", 2},
      {"  map mean", "ms_map_mean", 2},
      {"  map median", "ms_map_median", 2},
      {"  map p99", "ms_map_p99", 2},
      {"  other (IMU propagation, degeneracy) median", "ms_other_median", 2},
      {"  other p99", "ms_other_p99", 2},
      {"points/scan in (median)", "points_in_median", 0},
      {"points/scan downsampled (median)", "points_used_median", 0},
      {"matched planes (median)", "matched_median", 0},
      {"IEKF iterations (mean)", "iterations_mean", 2},
      {"peak memory MiB (ru_maxrss)", "peak_rss_mib", 1},
      {"resident at end MiB (VmRSS)", "end_rss_mib", 1},
      {"wall s", "wall_s", 1},
      {"  in the pipeline s", "pipeline_s", 1},
      {"  reading + decoding s", "read_decode_s", 1},
      {"pipeline CPU s (all threads)", "pipeline_cpu_s", 1},
      {"pipeline CPU ms per scan (mean)", "pipeline_cpu_ms_per_scan", 2},
      {"real-time factor", "realtime_factor", 1},
  };
  const int w0 = 44, w = 14;
  t << std::left << std::setw(w0) << "" << std::right;
  for (const auto& r : runs) t << std::setw(w) << ("threads=" + fmt(get(r, "threads"), 0));
  t << "\n";
  for (const auto& row : rows) {
    t << std::left << std::setw(w0) << row.label << std::right;
    for (const auto& r : runs) t << std::setw(w) << fmt(get(r, row.key), row.prec);
    t << "\n";
  }
  t << std::left << std::setw(w0) << "final position (x y z)" << std::right;
  for (const auto& r : runs)
    t << "  " << fmt(get(r, "final_x"), 2) << " " << fmt(get(r, "final_y"), 2) << " " << fmt(get(r, "final_z"), 2);
  t << "\n";
  return t.str();
}

int bench(const BenchOptions& o) {
  if (!fs::exists(o.bag)) {
    std::cerr << "liuw bench: error: bag file '" << o.bag << "' does not exist\n";
    return 1;
  }
  const std::string cfg_path = o.config.empty() ? bag_sibling(o.bag, "config.yaml") : o.config;
  if (cfg_path.empty()) {
    std::cerr << "liuw bench: error: no --config given and no config.yaml next to " << o.bag << "\n";
    return 1;
  }
  if (o.single_run >= 0) return single_run(o, cfg_path);
  if (o.threads.empty()) {
    std::cerr << "liuw bench: error: --threads needs at least one thread count\n";
    return 2;
  }
  for (int t : o.threads)
    if (t < 0) {
      std::cerr << "liuw bench: error: --threads: " << t << " is not a thread count (0 = all cores)\n";
      return 2;
    }
  std::error_code ec;
  const std::string exe = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec) {
    std::cerr << "liuw bench: error: cannot resolve /proc/self/exe: " << ec.message() << "\n";
    return 1;
  }
  std::vector<std::string> jsons;
  std::vector<std::map<std::string, double>> runs;
  for (int t : o.threads) {
    std::cerr << "liuw bench: running the pipeline with " << t << " thread(s) in a fresh process...\n";
    std::string out;
    if (!run_child(exe, o, fs::absolute(cfg_path).string(), t, out)) {
      std::cerr << "liuw bench: error: the run with " << t << " thread(s) failed\n";
      return 1;
    }
    const size_t b = out.find('{'), e = out.rfind('}');
    if (b == std::string::npos || e == std::string::npos || e < b) {
      std::cerr << "liuw bench: error: the run with " << t << " thread(s) printed no figures\n";
      return 1;
    }
    jsons.push_back(out.substr(b, e - b + 1));
    runs.push_back(parse_figures(jsons.back()));
    std::cerr << "liuw bench:   " << fmt(runs.back()["ms_total_median"], 2) << " ms median, "
              << fmt(runs.back()["ms_total_p99"], 2) << " ms p99 per scan, real-time factor "
              << fmt(runs.back()["realtime_factor"], 1) << "x\n";
  }
  const int nproc = static_cast<int>(std::thread::hardware_concurrency());
  const std::string cpu = cpu_model();
  std::ostringstream js;
  js << "{\n  \"bag\": " << eval::json_string(fs::absolute(o.bag).string()) << ",\n  \"config\": "
     << eval::json_string(fs::absolute(cfg_path).string()) << ",\n  \"nproc\": " << nproc << ",\n  \"cpu\": "
     << eval::json_string(cpu) << ",\n  \"note\": " << eval::json_string(kTimingNote) << ",\n  \"runs\": [";
  for (size_t i = 0; i < jsons.size(); ++i) {
    // Re-indent the child's object by two levels.
    std::string s = jsons[i];
    for (size_t p = s.find('\n'); p != std::string::npos; p = s.find('\n', p + 1)) s.insert(p + 1, "    ");
    js << (i ? "," : "") << "\n    " << s;
  }
  js << "\n  ]\n}\n";
  const std::string txt = table(o, cfg_path, runs, nproc, cpu);
  if (o.json)
    std::cout << js.str();
  else
    std::cout << txt;
  if (!o.out.empty()) {
    fs::create_directories(o.out, ec);
    std::ofstream(fs::path(o.out) / "bench.json") << js.str();
    std::ofstream(fs::path(o.out) / "bench.txt") << txt;
    if (!fs::exists(fs::path(o.out) / "bench.json")) {
      std::cerr << "liuw bench: error: cannot write " << (fs::path(o.out) / "bench.json").string() << "\n";
      return 1;
    }
    std::cerr << "liuw bench: figures written to " << (fs::path(o.out) / "bench.json").string() << " and bench.txt\n";
  }
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<BenchOptions>();
  auto* cmd = app.add_subcommand(
      "bench", "Time the odometry on a bag per thread count (ms per scan, memory, real-time factor); writes no trajectory");
  cmd->add_option("bag", opt->bag, "Input bag: ROS1 .bag, .mcap, rosbag2 folder or .db3")->required();
  cmd->add_option("--config,-c", opt->config, "YAML config (default: config.yaml next to the bag)");
  cmd->add_option("--threads,-j", opt->threads, "Comma-separated thread counts, one fresh run each (0 = all cores)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--out,-o", opt->out, "Also write DIR/bench.json and DIR/bench.txt");
  cmd->add_flag("--json", opt->json, "Print a JSON object instead of the table");
  cmd->add_option("--single-run", opt->single_run, "internal: one run with N threads, JSON on stdout")->group("");
  cmd->callback([opt, &exit_code]() { exit_code = bench(*opt); });
}

}  // namespace liuw::apps
