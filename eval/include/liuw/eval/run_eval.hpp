// `liuw eval`: APE, RPE and the paper's control-point errors of one estimate against ground truth.
// The CLI wrapper (apps/cmd_eval.cpp) only fills EvalOptions and calls run_eval.
#pragma once

#include <optional>
#include <ostream>
#include <string>

#include "liuw/eval/alignment.hpp"
#include "liuw/eval/error_stats.hpp"
#include "liuw/eval/metrics.hpp"
#include "liuw/eval/trajectory.hpp"

namespace liuw::eval {

/// Options of one evaluation; defaults are evo_ape / evo_rpe's.
struct EvalOptions {
  std::string est_path;                            ///< estimate (TUM: liuw run's trajectory.tum)
  std::string gt_path;                             ///< ground truth, same format
  std::string points_path;                         ///< control points "t,x,y,z"; empty: no TotalErr/AvgErr
  TrajectoryFormat format = TrajectoryFormat::kTum;
  AlignMode align = AlignMode::kNone;              ///< our frame is the global one: no alignment by default
  double delta = 1.0;                              ///< RPE delta
  DeltaUnit delta_unit = DeltaUnit::kFrames;
  double t_max_diff = 0.01;                        ///< max. |dt| for association [s] (TUM only)
  /// > 0: evaluate only the first max_distance metres of ground-truth path (the associated pairs up to there and
  /// the control points up to the last kept stamp); 0: the whole trajectory.
  double max_distance = 0.0;
  bool json = false;                               ///< print one JSON object instead of the table
};

struct EvalResult {
  ErrorStats ape;
  ErrorStats rpe;
  std::optional<ControlPointErrors> points;  ///< set when points_path was given
  Similarity alignment;                      ///< identity unless --align
  std::size_t n_est = 0;                     ///< poses read
  std::size_t n_gt = 0;
  std::size_t n_associated = 0;              ///< pairs used by APE (after --max-distance)
  double t_end = 0.0;                        ///< stamp of the last pair used (TUM)
  double max_distance = 0.0;                 ///< the segment evaluated (EvalOptions::max_distance; 0: all)
  /// The run's span (TUM): the estimate's first and last stamps. Ground truth and control points outside it are
  /// not part of the run (`liuw run --start/--duration`, or a run that ended early) and are cut.
  double t_first = 0.0, t_last = 0.0;
  std::size_t n_gt_in_span = 0;              ///< ground-truth poses within the span (+- t_max_diff)
  std::size_t points_outside_span = 0;       ///< control points cut (not used)
  /// Origin of the relative times printed: run_info.json's t0 next to the estimate (the run's first message),
  /// else the ground truth's first stamp. NaN for KITTI.
  double t0 = 0.0;
  std::string t0_source;
  std::string frame;                         ///< run_info.json's frame ("" when unknown)
};

/// Reads, cuts the ground truth and the control points to the estimate's span, associates, aligns and computes
/// everything. Throws EvalError on bad input.
EvalResult evaluate(const EvalOptions& options);

/// `{"ape": {...}, "rpe": {...}, "n_associated"[, "max_distance"][, "total_err", "avg_err", "n_points"]}`.
std::string format_json(const EvalResult& result);

/// A readable table.
std::string format_table(const EvalResult& result, const EvalOptions& options);

/// Runs evaluate() and prints to `out`; errors go to `err` as "liuw eval: error: ...". Returns the exit code.
int run_eval(const EvalOptions& options, std::ostream& out, std::ostream& err);

}  // namespace liuw::eval
