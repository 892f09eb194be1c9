// `liuw report DIR...`: Table II-style Markdown and the paper-like figures (Fig. 7, Fig. 9, top view, mode
// timeline) and a map figure per run (top and side view of its map.pcd with the trajectory, the UWB anchors and
// zones and the control points) for one or more `liuw run` / liuw_node folders. C++ computes the metrics and
// writes the plot data (REPORT_DIR/data/); scripts/report.py (matplotlib, Agg) draws the PNGs. Times in figures
// and tables are seconds after each run's first message (run_info.json's t0).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "liuw/eval/run_metrics.hpp"

namespace liuw::eval {

/// The UWB set-up the map figures draw: surveyed anchors and coverage zones (spheres, eq. 18) in G.
struct UwbLayout {
  struct Anchor {
    int id = 0;
    Eigen::Vector3d p_G = Eigen::Vector3d::Zero();
  };
  struct Zone {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    double radius = 0.0;
  };
  std::vector<Anchor> anchors;
  std::vector<Zone> zones;
};

struct ReportOptions {
  std::vector<std::string> run_dirs;   ///< `liuw run` output folders, in table order
  std::string out_dir;                 ///< "" = default_report_dir(run_dirs)
  std::string gt_path;                 ///< overrides every run_info.json's "groundtruth" when non-empty
  std::string points_path;             ///< overrides "control_points" when non-empty
  std::string python = "/usr/bin/python3";  ///< interpreter with Debian's numpy/matplotlib
  std::string script;                  ///< scripts/report.py (see find_report_script)
  bool figures = true;                 ///< false: report.md and data only
  /// The UWB layout of a run's config file (run_info.json's "config"); eval parses no configs, so the caller
  /// (apps/cmd_report.cpp, with io's parser) supplies it. Empty or throwing: no anchors drawn for that run.
  std::function<UwbLayout(const std::string& config_path)> uwb_layout;
};

/// <parent of the first run folder>/report, e.g. out/full -> out/report.
std::string default_report_dir(const std::vector<std::string>& run_dirs);

/// scripts/report.py: $LIUW_REPORT_SCRIPT, else <source_dir>/scripts/report.py, else
/// <dir of this executable>/../share/liuw/scripts/report.py. Throws EvalError when none exists.
std::string find_report_script(const std::string& source_dir);

/// Writes REPORT_DIR/data/index.json and one CSV per run / ground truth / control-point file; `layouts` (one per
/// run, or empty) the UWB anchors and zones of each run.
void write_plot_data(const std::vector<RunFolder>& runs, const std::vector<RunMetrics>& metrics,
                     const std::string& data_dir, const std::vector<UwbLayout>& layouts = {});

/// Runs `python script --data DATA --out OUT`; throws EvalError with the script's output on failure.
void run_plot_script(const ReportOptions& options, const std::string& data_dir, const std::string& out_dir);

/// Everything: reads the runs, writes report.md, data and figures. Prints a summary to `out`, errors to `err`
/// ("liuw report: error: ..."). Returns the exit code.
int run_report(const ReportOptions& options, std::ostream& out, std::ostream& err);

}  // namespace liuw::eval
