#include "liuw/eval/report.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <utility>

#include "liuw/eval/consistency.hpp"
#include "liuw/eval/eval_error.hpp"
#include "liuw/eval/json_text.hpp"

namespace liuw::eval {
namespace fs = std::filesystem;
namespace {

/// The figures scripts/report.py writes, with their captions (paper figure in brackets).
const std::array<std::pair<const char*, const char*>, 5> kFigures{{
    {"fig_xz_time.png", "X and Z against time since the first message, every run and the ground truth (cf. Fig. 7)"},
    {"fig_covariance.png", "X and Z position covariance along the tunnel with the degeneracy threshold (cf. Fig. 9)"},
    {"fig_top_view.png", "Top view (x-y) of all trajectories and the ground truth"},
    {"fig_modes.png", "Motion mode of every scan against time since the first message, one row per run"},
    {"fig_consistency.png",
     "Error of every run against its own +-3 sigma per axis (along the roadway, lateral, vertical; roll, pitch, yaw "
     "of Log(R_gt^T R_est)), as OpenVINS' ov_eval draws it: a consistent filter keeps the error inside"},
}};

/// The map figure of run k (scripts/report.py draws one per run with a map.pcd).
std::string map_figure(std::size_t k) { return "fig_map_" + std::to_string(k) + ".png"; }

/// The run's time origin: run_info.json's t0, or (folders of older versions) its first scan.
double time_origin(const RunFolder& run) {
  if (std::isfinite(run.info.t0)) return run.info.t0;
  return run.scans.empty() ? 0.0 : run.scans.front().t;
}

std::string vec_json(const Eigen::Vector3d& v) {
  return "[" + json_number(v.x()) + ", " + json_number(v.y()) + ", " + json_number(v.z()) + "]";
}

std::string layout_json(const UwbLayout& layout) {
  std::ostringstream o;
  o << "\"anchors\": [";
  for (std::size_t i = 0; i < layout.anchors.size(); ++i) {
    o << (i ? ", " : "") << "{\"id\": " << layout.anchors[i].id << ", \"p_G\": " << vec_json(layout.anchors[i].p_G)
      << "}";
  }
  o << "], \"zones\": [";
  for (std::size_t i = 0; i < layout.zones.size(); ++i) {
    o << (i ? ", " : "") << "{\"center\": " << vec_json(layout.zones[i].center)
      << ", \"radius\": " << json_number(layout.zones[i].radius) << "}";
  }
  o << "]";
  return o.str();
}

std::ofstream open_output(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw EvalError(where(path, 0, "cannot write"));
  out.precision(17);
  return out;
}

/// Cumulative path length of `traj` at time t (linear between poses, clamped to the ends).
class ArcLength {
 public:
  explicit ArcLength(const Trajectory& traj) : stamps_(traj.stamps), s_(traj.size(), 0.0) {
    for (std::size_t i = 1; i < traj.size(); ++i) {
      s_[i] = s_[i - 1] + (traj.poses[i].p_G_I - traj.poses[i - 1].p_G_I).norm();
    }
  }
  double at(double t) const {
    if (t <= stamps_.front()) return s_.front();
    if (t >= stamps_.back()) return s_.back();
    const auto k = static_cast<std::size_t>(std::lower_bound(stamps_.begin(), stamps_.end(), t) - stamps_.begin());
    const double a = (t - stamps_[k - 1]) / (stamps_[k] - stamps_[k - 1]);
    return (1.0 - a) * s_[k - 1] + a * s_[k];
  }

 private:
  std::vector<double> stamps_;
  std::vector<double> s_;
};

/// Per scan: position, covariance, degeneracy measure, distance along the tunnel and mode.
void write_series(const RunFolder& run, const Trajectory* gt, const std::string& path) {
  std::ofstream out = open_output(path);
  out << "t,x,y,z,var_px,var_py,var_pz,sigma_p_max,dist,mode\n";
  std::optional<ArcLength> along_gt;
  if (gt != nullptr) along_gt.emplace(*gt);
  double dist_est = 0.0;
  for (std::size_t i = 0; i < run.scans.size(); ++i) {
    const ScanRow& r = run.scans[i];
    if (i > 0) {
      const ScanRow& p = run.scans[i - 1];
      dist_est += std::sqrt((r.x - p.x) * (r.x - p.x) + (r.y - p.y) * (r.y - p.y) + (r.z - p.z) * (r.z - p.z));
    }
    out << r.t << ',' << r.x << ',' << r.y << ',' << r.z << ',' << r.var_px << ',' << r.var_py << ',' << r.var_pz
        << ',' << r.sigma_p_max << ',' << (along_gt ? along_gt->at(r.t) : dist_est) << ',' << r.mode << '\n';
  }
}

/// Per scan of a run with the full pose covariance in scans.csv: error and sigma on the nine axes of
/// evaluate_consistency (metres, radians). Returns false (nothing written) when the run has no ground truth or its
/// scans.csv lacks the covariance columns (folders of older versions); any other problem of the file is an
/// EvalError naming it, not a figure silently left out.
bool write_consistency(const RunFolder& run, const Trajectory* gt, const std::string& path) {
  const std::string scans = (fs::path(run.dir) / "scans.csv").string();
  if (gt == nullptr || !has_pose_covariance(scans)) return false;
  const ConsistencyResult c = evaluate_consistency(scans, *gt);
  std::ofstream out = open_output(path);
  out << "t";
  for (const char* axis : kConsistencyAxes) out << ",e_" << axis << ",s_" << axis;
  out << ",mode\n";
  for (const ScanConsistency& r : c.scans) {
    out << r.t;
    for (std::size_t a = 0; a < kConsistencyAxes.size(); ++a) out << ',' << r.error[a] << ',' << r.sigma[a];
    out << ',' << r.mode << '\n';
  }
  return true;
}

void write_positions(const Trajectory& traj, const std::string& path) {
  std::ofstream out = open_output(path);
  out << "t,x,y,z\n";
  for (std::size_t i = 0; i < traj.size(); ++i) {
    const auto& p = traj.poses[i].p_G_I;
    out << traj.stamps[i] << ',' << p.x() << ',' << p.y() << ',' << p.z() << '\n';
  }
}

void write_points(const std::vector<ControlPoint>& points, const std::string& path) {
  std::ofstream out = open_output(path);
  out << "t,x,y,z\n";
  for (const ControlPoint& p : points) out << p.t << ',' << p.p_G.x() << ',' << p.p_G.y() << ',' << p.p_G.z() << '\n';
}

/// Copies each distinct source file once into data/, returning its name there ("" when unreadable).
class DataFiles {
 public:
  explicit DataFiles(std::string dir) : dir_(std::move(dir)) {}

  const Trajectory* gt(const std::string& path, std::string& name) {
    name.clear();
    if (path.empty()) return nullptr;
    if (gts_.count(path) == 0) {
      try {
        gts_[path] = read_tum(path);
        gt_names_[path] = "gt_" + std::to_string(gt_names_.size()) + ".csv";
        write_positions(gts_[path], (fs::path(dir_) / gt_names_[path]).string());
      } catch (const EvalError&) {
        gts_.erase(path);
        return nullptr;  // the table already lists why
      }
    }
    name = gt_names_[path];
    return &gts_[path];
  }

  std::string points(const std::string& path) {
    if (path.empty()) return "";
    if (point_names_.count(path) == 0) {
      try {
        const std::string name = "points_" + std::to_string(point_names_.size()) + ".csv";
        write_points(read_control_points(path), (fs::path(dir_) / name).string());
        point_names_[path] = name;
      } catch (const EvalError&) {
        return "";
      }
    }
    return point_names_[path];
  }

 private:
  std::string dir_;
  std::map<std::string, Trajectory> gts_;
  std::map<std::string, std::string> gt_names_;
  std::map<std::string, std::string> point_names_;
};

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string exe_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

std::string report_markdown(const std::vector<RunFolder>& runs, const std::vector<RunMetrics>& metrics,
                            const std::string& out_dir) {
  std::ostringstream md;
  md << "# liuw report\n\n"
     << "Errors in metres at the control points (TotalErr = sum |p_gt - p_es|, AvgErr = TotalErr / N, the paper's "
        "Table II) and against the ground truth (ATE = translation RMSE after time association with max. 0.01 s, "
        "no alignment; final error = error of the last associated pose). Times per scan from run_info.json.\n\n"
     << format_metrics_table(metrics) << "\nRuns:\n";
  for (std::size_t k = 0; k < metrics.size(); ++k) {
    const RunMetrics& m = metrics[k];
    char t0[64];
    std::snprintf(t0, sizeof t0, "%.9f", time_origin(runs[k]));
    md << "- " << m.label << ": ground truth `" << (m.gt_path.empty() ? "none" : m.gt_path) << "`, control points `"
       << (m.points_path.empty() ? "none" : m.points_path) << "`; times in seconds after t0 = " << t0
       << (std::isfinite(runs[k].info.t0) ? " (its first message)" : " (its first scan)");
    if (runs[k].info.start > 0.0 || runs[k].info.duration > 0.0) {
      md << ", window from " << runs[k].info.start << " s"
         << (runs[k].info.duration > 0.0 ? " for " + json_number(runs[k].info.duration) + " s" : std::string());
    }
    md << "\n";
  }
  std::vector<std::pair<std::string, std::string>> figures(kFigures.begin(), kFigures.end());
  for (std::size_t k = 0; k < runs.size(); ++k) {
    figures.emplace_back(map_figure(k), "Map of " + runs[k].info.label +
                                            " (map.pcd): top view without the roof and side view along the "
                                            "trajectory, coloured by height, with the trajectory, the UWB anchors "
                                            "and zones and the control points");
  }
  bool header = false;
  for (const auto& [file, caption] : figures) {
    if (!fs::exists(fs::path(out_dir) / file)) continue;
    if (!header) md << "\n## Figures\n";
    header = true;
    md << "\n" << caption << "\n\n![" << caption << "](" << file << ")\n";
  }
  return md.str();
}

}  // namespace

std::string default_report_dir(const std::vector<std::string>& run_dirs) {
  if (run_dirs.empty()) throw EvalError("no run folder given");
  fs::path first = fs::absolute(run_dirs.front()).lexically_normal();
  if (!first.has_filename()) first = first.parent_path();  // trailing '/'
  return (first.parent_path() / "report").string();
}

std::string find_report_script(const std::string& source_dir) {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("LIUW_REPORT_SCRIPT")) candidates.emplace_back(env);
  if (!source_dir.empty()) candidates.push_back(fs::path(source_dir) / "scripts" / "report.py");
  const std::string exe = exe_dir();
  if (!exe.empty()) candidates.push_back(fs::path(exe) / ".." / "share" / "liuw" / "scripts" / "report.py");
  std::string tried;
  for (const fs::path& c : candidates) {
    if (fs::is_regular_file(c)) return c.lexically_normal().string();
    tried += " " + c.string();
  }
  throw EvalError("cannot find scripts/report.py (tried:" + tried + "); set LIUW_REPORT_SCRIPT");
}

void write_plot_data(const std::vector<RunFolder>& runs, const std::vector<RunMetrics>& metrics,
                     const std::string& data_dir, const std::vector<UwbLayout>& layouts) {
  fs::create_directories(data_dir);
  DataFiles files(data_dir);
  std::ofstream index = open_output((fs::path(data_dir) / "index.json").string());
  index << "{\"runs\": [";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    std::string gt_name;
    const Trajectory* gt = files.gt(metrics[k].gt_path, gt_name);
    const std::string series = "run_" + std::to_string(k) + ".csv";
    const fs::path map = fs::path(runs[k].dir) / "map.pcd";
    write_series(runs[k], gt, (fs::path(data_dir) / series).string());
    const std::string consistency = "consistency_" + std::to_string(k) + ".csv";
    const bool has_consistency = write_consistency(runs[k], gt, (fs::path(data_dir) / consistency).string());
    index << (k ? ", " : "") << "{\"label\": " << json_string(runs[k].info.label)
          << ", \"series\": " << json_string(series) << ", \"gt\": " << json_string(gt_name)
          << ", \"consistency\": " << json_string(has_consistency ? consistency : std::string())
          << ", \"points\": " << json_string(files.points(metrics[k].points_path))
          << ", \"threshold_p\": " << json_number(runs[k].info.threshold_p)
          << ", \"t0\": " << json_number(time_origin(runs[k]))
          << ", \"t_first\": " << json_number(runs[k].scans.empty() ? 0.0 : runs[k].scans.front().t)
          << ", \"t_last\": " << json_number(runs[k].scans.empty() ? 0.0 : runs[k].scans.back().t)
          << ", \"map\": " << json_string(fs::exists(map) ? fs::absolute(map).string() : std::string())
          << ", \"map_figure\": " << json_string(map_figure(k)) << ", "
          << layout_json(k < layouts.size() ? layouts[k] : UwbLayout{}) << "}";
  }
  index << "]}\n";
}

void run_plot_script(const ReportOptions& options, const std::string& data_dir, const std::string& out_dir) {
  const std::string command = shell_quote(options.python) + " " + shell_quote(options.script) + " --data " +
                              shell_quote(data_dir) + " --out " + shell_quote(out_dir) + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) throw EvalError("cannot start " + options.python);
  std::string output;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) output += buf.data();
  const int status = pclose(pipe);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 0) return;
  std::string hint;
  if (code == 127) hint = " (interpreter not found: install Debian's python3)";
  if (output.find("matplotlib") != std::string::npos) hint = " (install Debian's python3-matplotlib)";
  throw EvalError("figure script " + options.script + " failed with exit code " + std::to_string(code) + hint +
                  ":\n" + output);
}

int run_report(const ReportOptions& options, std::ostream& out, std::ostream& err) {
  try {
    const std::string out_dir = options.out_dir.empty() ? default_report_dir(options.run_dirs) : options.out_dir;
    std::vector<RunFolder> runs;
    std::vector<RunMetrics> metrics;
    for (const std::string& dir : options.run_dirs) {
      runs.push_back(read_run_folder(dir));
      metrics.push_back(compute_run_metrics(runs.back(), options.gt_path, options.points_path));
    }
    fs::create_directories(out_dir);
    const std::string data_dir = (fs::path(out_dir) / "data").string();
    std::vector<UwbLayout> layouts(runs.size());
    if (options.uwb_layout) {
      for (std::size_t k = 0; k < runs.size(); ++k) {
        const std::string config = resolve_run_path(runs[k].info.config, runs[k].dir);
        if (config.empty() || !fs::exists(config)) continue;
        try {
          layouts[k] = options.uwb_layout(config);
        } catch (const std::exception& e) {
          err << "liuw report: warning: no UWB anchors in the map of " << runs[k].info.label << ": " << e.what()
              << "\n";
        }
      }
    }
    write_plot_data(runs, metrics, data_dir, layouts);
    std::string figure_error;
    if (options.figures) {
      try {
        run_plot_script(options, data_dir, out_dir);
      } catch (const EvalError& e) {
        figure_error = e.what();
      }
    }
    const std::string md_path = (fs::path(out_dir) / "report.md").string();
    open_output(md_path) << report_markdown(runs, metrics, out_dir);
    out << format_metrics_table(metrics) << "\nwrote " << md_path << "\n";
    if (!figure_error.empty()) {
      err << "liuw report: error: " << figure_error << "\n(report.md was written without figures)\n";
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    err << "liuw report: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace liuw::eval
