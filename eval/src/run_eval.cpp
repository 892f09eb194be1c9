#include "liuw/eval/run_eval.hpp"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "liuw/eval/association.hpp"
#include "liuw/eval/eval_error.hpp"
#include "liuw/eval/json_text.hpp"

namespace liuw::eval {
namespace {

std::string stats_json(const ErrorStats& s) {
  std::ostringstream o;
  o << "{\"rmse\": " << json_number(s.rmse) << ", \"mean\": " << json_number(s.mean)
    << ", \"median\": " << json_number(s.median) << ", \"std\": " << json_number(s.std)
    << ", \"min\": " << json_number(s.min) << ", \"max\": " << json_number(s.max) << "}";
  return o.str();
}

std::string stats_row(const char* name, const ErrorStats& s) {
  char buf[200];
  std::snprintf(buf, sizeof(buf), "%-10s %6zu %12.6f %12.6f %12.6f %12.6f %12.6f %12.6f\n", name, s.n, s.rmse,
                s.mean, s.median, s.std, s.min, s.max);
  return buf;
}

/// For messages: `digits` significant digits, no trailing noise (0.3, not 0.29999999999999999).
std::string short_number(double v, int digits = 6) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  return buf;
}

const char* align_name(AlignMode mode) {
  switch (mode) {
    case AlignMode::kSe3: return "SE(3) Umeyama";
    case AlignMode::kSim3: return "Sim(3) Umeyama";
    default: return "none";
  }
}

}  // namespace

EvalResult evaluate(const EvalOptions& options) {
  if (!options.points_path.empty() && options.format == TrajectoryFormat::kKitti) {
    throw EvalError("--points needs times: use TUM trajectories (KITTI files have no timestamps)");
  }
  if (!(options.t_max_diff >= 0.0)) throw EvalError("--t-max-diff must be >= 0");
  if (!(options.max_distance >= 0.0)) throw EvalError("--max-distance must be >= 0");
  Trajectory est = read_trajectory(options.est_path, options.format);
  const Trajectory gt = read_trajectory(options.gt_path, options.format);
  EvalResult result;
  result.n_est = est.size();
  result.n_gt = gt.size();
  AssociatedPair pair = options.format == TrajectoryFormat::kTum ? associate(gt, est, options.t_max_diff)
                                                                 : pair_by_index(gt, est);
  if (options.max_distance > 0.0) {
    const std::size_t n = poses_within_path_length(pair.ref, options.max_distance);
    if (n < 2) {
      throw EvalError("--max-distance " + short_number(options.max_distance) +
                      " m keeps fewer than 2 associated poses of " + options.gt_path);
    }
    std::vector<std::size_t> ids(n);
    std::iota(ids.begin(), ids.end(), std::size_t{0});
    pair.ref = select(pair.ref, ids);
    pair.est = select(pair.est, ids);
  }
  result.n_associated = pair.est.size();
  result.max_distance = options.max_distance;
  if (pair.est.has_stamps()) result.t_end = pair.est.stamps.back();
  if (options.align != AlignMode::kNone) {
    result.alignment = align(pair.ref, pair.est, options.align);
    apply(result.alignment, est);  // the full estimate too, for the control points
  }
  result.ape = compute_stats(ape_translation(pair.ref, pair.est));
  result.rpe = compute_stats(rpe_translation(pair.ref, pair.est, options.delta, options.delta_unit));
  if (!options.points_path.empty()) {
    std::vector<ControlPoint> points = read_control_points(options.points_path);
    if (options.max_distance > 0.0) {
      points.erase(std::remove_if(points.begin(), points.end(),
                                  [&](const ControlPoint& c) { return c.t > result.t_end; }),
                   points.end());
      if (points.empty()) {
        throw EvalError(options.points_path + ": no control point within the first " +
                        short_number(options.max_distance) + " m (t <= " + short_number(result.t_end, 15) + " s)");
      }
    }
    result.points = control_point_errors(est, points, options.points_path);
  }
  return result;
}

std::string format_json(const EvalResult& result) {
  std::ostringstream o;
  o << "{\"ape\": " << stats_json(result.ape) << ", \"rpe\": " << stats_json(result.rpe)
    << ", \"n_associated\": " << result.n_associated;
  if (result.max_distance > 0.0) o << ", \"max_distance\": " << json_number(result.max_distance);
  if (result.points) {
    o << ", \"total_err\": " << json_number(result.points->total_err)
      << ", \"avg_err\": " << json_number(result.points->avg_err)
      << ", \"n_points\": " << result.points->errors.size();
  }
  o << "}\n";
  return o.str();
}

std::string format_table(const EvalResult& result, const EvalOptions& options) {
  std::ostringstream o;
  o << "estimate:     " << options.est_path << " (" << result.n_est << " poses)\n"
    << "ground truth: " << options.gt_path << " (" << result.n_gt << " poses)\n"
    << "associated:   " << result.n_associated << " pairs"
    << (options.format == TrajectoryFormat::kTum ? " (max. time diff " + json_number(options.t_max_diff) + " s)"
                                                 : std::string(" (by index)"))
    << (options.max_distance > 0.0 ? " within the first " + short_number(options.max_distance) +
                                         " m of ground-truth path" +
                                         (options.format == TrajectoryFormat::kTum
                                              ? " (to t = " + short_number(result.t_end, 15) + " s)"
                                              : std::string())
                                   : std::string())
    << "\nalignment:    " << align_name(options.align);
  if (options.align == AlignMode::kSim3) o << " (scale " << json_number(result.alignment.scale) << ")";
  o << "\nRPE delta:    " << json_number(options.delta)
    << (options.delta_unit == DeltaUnit::kFrames ? " frame(s)" : " m") << ", consecutive pairs\n\n";
  char header[200];
  std::snprintf(header, sizeof(header), "%-10s %6s %12s %12s %12s %12s %12s %12s\n", "metric [m]", "n", "rmse",
                "mean", "median", "std", "min", "max");
  o << header << stats_row("APE", result.ape) << stats_row("RPE", result.rpe);
  if (result.points) {
    char buf[200];
    std::snprintf(buf, sizeof(buf), "\ncontrol points: %zu   TotalErr %.6f m   AvgErr %.6f m\n",
                  result.points->errors.size(), result.points->total_err, result.points->avg_err);
    o << buf;
  }
  return o.str();
}

int run_eval(const EvalOptions& options, std::ostream& out, std::ostream& err) {
  try {
    const EvalResult result = evaluate(options);
    out << (options.json ? format_json(result) : format_table(result, options));
    return 0;
  } catch (const std::exception& e) {
    err << "liuw eval: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace liuw::eval
