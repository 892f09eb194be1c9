// The numbers of one run for the report's Table II: TotalErr / AvgErr at the control points, ATE against the
// ground truth (no alignment: our frame is the global one), final error and timing.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "liuw/eval/metrics.hpp"
#include "liuw/eval/run_folder.hpp"

namespace liuw::eval {

struct RunMetrics {
  std::string label;
  std::string gt_path;      ///< resolved ground-truth path ("" when none)
  std::string points_path;  ///< resolved control-points path ("" when none)
  std::optional<ControlPointErrors> points;
  std::optional<double> ate_rmse;   ///< APE translation RMSE, association max. diff 0.01 s
  std::optional<double> final_err;  ///< APE of the last associated pose pair
  double median_ms = 0.0;
  double p99_ms = 0.0;
  std::size_t scans = 0;
  std::size_t points_outside_span = 0;  ///< control points outside the run's time span: cut, not used
  std::size_t points_read = 0;          ///< control points in the file
  std::vector<std::string> problems;  ///< metrics that could not be computed, with the reason
};

/// Computes the metrics of `run`; gt_override / points_override (non-empty) replace run_info's paths.
/// Control points outside the run's time span (its first to last pose: `liuw run --start/--duration`) are cut
/// and counted (the table lists them). A metric that fails is reported in `problems` and its cell stays empty,
/// never silently skipped.
RunMetrics compute_run_metrics(const RunFolder& run, const std::string& gt_override,
                               const std::string& points_override);

/// The Markdown table (one row per run) plus a list of the problems.
std::string format_metrics_table(const std::vector<RunMetrics>& runs);

}  // namespace liuw::eval
