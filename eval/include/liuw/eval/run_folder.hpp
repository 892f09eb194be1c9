// Reading one `liuw run` output folder: run_info.json, trajectory.tum and scans.csv.
#pragma once

#include <string>
#include <vector>

#include "liuw/eval/trajectory.hpp"

namespace liuw::eval {

/// DIR/run_info.json (flat object written by `liuw run`). Missing numbers stay NaN.
struct RunInfo {
  std::string label;
  std::string bag;
  std::string config;
  std::string groundtruth;     ///< "" when the run had none
  std::string control_points;  ///< "" when the run had none
  double threshold_p = 0.0;
  double threshold_r = 0.0;
  double scans = 0.0;
  double median_ms = 0.0;
  double p99_ms = 0.0;
  double realtime_factor = 0.0;
  double t0 = 0.0;             ///< absolute time of the first message [s] (NaN in folders of older versions)
  double start = 0.0;          ///< window start [s after t0] (`liuw run --start`)
  double duration = 0.0;       ///< window length [s]; 0: to the end
  std::string frame;           ///< "G", "local" (started without a surveyed pose), "" when not recorded
};

/// The columns of DIR/scans.csv the report uses (one row per scan).
struct ScanRow {
  double t = 0.0;
  std::string mode;  ///< INIT, LIU, LIO or LIW
  double x = 0.0, y = 0.0, z = 0.0;
  double var_px = 0.0, var_py = 0.0, var_pz = 0.0;  ///< position covariance diagonal [m^2]
  double sigma_p_max = 0.0;                         ///< degeneracy measure (compared with threshold_p)
};

struct RunFolder {
  std::string dir;
  RunInfo info;
  Trajectory trajectory;  ///< DIR/trajectory.tum
  std::vector<ScanRow> scans;
};

/// Parses run_info.json; "label" is required, the other keys optional (a wrong type is an error).
RunInfo read_run_info(const std::string& path);

/// Parses scans.csv by header names (column order free). Throws EvalError naming file and line.
std::vector<ScanRow> read_scans_csv(const std::string& path);

/// Reads the three files of a run folder.
RunFolder read_run_folder(const std::string& dir);

/// Resolves a path stored in run_info.json: absolute or existing relative to the working directory as is,
/// otherwise relative to the run folder. "" stays "".
std::string resolve_run_path(const std::string& path, const std::string& run_dir);

}  // namespace liuw::eval
