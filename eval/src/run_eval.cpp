#include "liuw/eval/run_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numeric>
#include <sstream>

#include "liuw/eval/association.hpp"
#include "liuw/eval/eval_error.hpp"
#include "liuw/eval/json_text.hpp"
#include "liuw/eval/run_folder.hpp"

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

/// A relative time for the table: t - t0 with 3 decimals.
std::string rel(double t, double t0) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.3f", t - t0);
  return buf;
}

/// The poses of `traj` with stamps in [lo, hi].
Trajectory cut_to(const Trajectory& traj, double lo, double hi) {
  std::vector<std::size_t> ids;
  for (std::size_t i = 0; i < traj.size(); ++i) {
    if (traj.stamps[i] >= lo && traj.stamps[i] <= hi) ids.push_back(i);
  }
  return select(traj, ids);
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
  Trajectory gt = read_trajectory(options.gt_path, options.format);
  EvalResult result;
  result.n_est = est.size();
  result.n_gt = gt.size();
  result.t0 = std::numeric_limits<double>::quiet_NaN();
  const bool stamped = options.format == TrajectoryFormat::kTum && est.size() > 0;
  if (stamped) {
    // A `liuw run` folder: its run_info.json gives the time origin and the frame. (A folder of an older version,
    // or a malformed file, leaves the ground truth's first stamp as the origin.)
    const std::filesystem::path info = std::filesystem::path(options.est_path).parent_path() / "run_info.json";
    if (std::filesystem::exists(info)) {
      try {
        const RunInfo run = read_run_info(info.string());
        if (std::isfinite(run.t0)) {
          result.t0 = run.t0;
          result.t0_source = "the run's first message, " + info.string();
        }
        result.frame = run.frame;
      } catch (const EvalError&) {
      }
    }
    if (!std::isfinite(result.t0) && gt.size() > 0) {
      result.t0 = gt.stamps.front();
      result.t0_source = "the ground truth's first pose";
    }
    result.t_first = est.stamps.front();
    result.t_last = est.stamps.back();
    gt = cut_to(gt, result.t_first - options.t_max_diff, result.t_last + options.t_max_diff);
    result.n_gt_in_span = gt.size();
    if (gt.size() == 0) {
      throw EvalError(options.gt_path + ": no ground-truth pose within the estimate's span " +
                      short_number(result.t_first, 16) + " .. " + short_number(result.t_last, 16) + " s");
    }
  }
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
    const std::size_t n_read = points.size();
    points.erase(std::remove_if(points.begin(), points.end(),
                                [&](const ControlPoint& c) { return c.t < result.t_first || c.t > result.t_last; }),
                 points.end());
    result.points_outside_span = n_read - points.size();
    if (points.empty()) {
      throw EvalError(options.points_path + ": none of its " + std::to_string(n_read) +
                      " control points lies within the estimate's span (t = " + rel(result.t_first, result.t0) +
                      " .. " + rel(result.t_last, result.t0) + " s after t0)");
    }
    if (options.max_distance > 0.0) {
      points.erase(std::remove_if(points.begin(), points.end(),
                                  [&](const ControlPoint& c) { return c.t > result.t_end; }),
                   points.end());
      if (points.empty()) {
        throw EvalError(options.points_path + ": no control point within the first " +
                        short_number(options.max_distance) + " m (t <= " + rel(result.t_end, result.t0) +
                        " s after t0)");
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
  if (std::isfinite(result.t0)) {
    o << ", \"t0\": " << json_number(result.t0) << ", \"t_first\": " << json_number(result.t_first - result.t0)
      << ", \"t_last\": " << json_number(result.t_last - result.t0) << ", \"n_gt_in_span\": " << result.n_gt_in_span;
  }
  if (result.points) {
    o << ", \"points_outside_span\": " << result.points_outside_span << ", \"total_err\": " << json_number(result.points->total_err)
      << ", \"avg_err\": " << json_number(result.points->avg_err)
      << ", \"n_points\": " << result.points->errors.size();
  }
  o << "}\n";
  return o.str();
}

std::string format_table(const EvalResult& result, const EvalOptions& options) {
  std::ostringstream o;
  const bool times = std::isfinite(result.t0);
  o << "estimate:     " << options.est_path << " (" << result.n_est << " poses"
    << (times ? ", t = " + rel(result.t_first, result.t0) + " .. " + rel(result.t_last, result.t0) + " s" : "")
    << ")\n"
    << "ground truth: " << options.gt_path << " (" << result.n_gt << " poses"
    << (times ? ", " + std::to_string(result.n_gt_in_span) + " within the estimate's span" : "") << ")\n";
  if (times) {
    char t0[64];
    std::snprintf(t0, sizeof(t0), "%.9f", result.t0);
    o << "times:        seconds after t0 = " << t0 << " (" << result.t0_source << ")\n";
  }
  o << "associated:   " << result.n_associated << " pairs"
    << (options.format == TrajectoryFormat::kTum ? " (max. time diff " + json_number(options.t_max_diff) + " s)"
                                                 : std::string(" (by index)"))
    << (options.max_distance > 0.0 ? " within the first " + short_number(options.max_distance) +
                                         " m of ground-truth path" +
                                         (times ? " (to t = " + rel(result.t_end, result.t0) + " s)" : std::string())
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
    if (result.points_outside_span > 0) {
      o << "                (" << result.points_outside_span
        << " more outside the estimate's span, not used: the run covers t = " << rel(result.t_first, result.t0)
        << " .. " << rel(result.t_last, result.t0) << " s)\n";
    }
  }
  if (result.frame == "local" && options.align == AlignMode::kNone) {
    o << "\nnote: the run is in a local frame (liuw run --start > 0: no surveyed start pose); errors against the "
         "global ground truth need --align se3\n";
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
