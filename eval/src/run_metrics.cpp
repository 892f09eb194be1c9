#include "liuw/eval/run_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "liuw/eval/association.hpp"
#include "liuw/eval/error_stats.hpp"

namespace liuw::eval {
namespace {

constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

/// A number cell; NaN (not computed) shows as a dash.
std::string cell(double v, const char* format = "%.3f") {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

/// A label inside a Markdown table cell: '|' escaped.
std::string md_text(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == '|') ? std::string("\\|") : std::string(1, c);
  return out;
}

}  // namespace

RunMetrics compute_run_metrics(const RunFolder& run, const std::string& gt_override,
                               const std::string& points_override) {
  RunMetrics m;
  m.label = run.info.label;
  m.gt_path = gt_override.empty() ? resolve_run_path(run.info.groundtruth, run.dir) : gt_override;
  m.points_path = points_override.empty() ? resolve_run_path(run.info.control_points, run.dir) : points_override;
  m.median_ms = run.info.median_ms;
  m.p99_ms = run.info.p99_ms;
  m.scans = run.scans.size();
  if (!m.points_path.empty()) {
    try {
      std::vector<ControlPoint> points = read_control_points(m.points_path);
      m.points_read = points.size();
      if (run.trajectory.has_stamps()) {
        const double t_first = run.trajectory.stamps.front(), t_last = run.trajectory.stamps.back();
        points.erase(std::remove_if(points.begin(), points.end(),
                                    [&](const ControlPoint& c) { return c.t < t_first || c.t > t_last; }),
                     points.end());
      }
      m.points_outside_span = m.points_read - points.size();
      m.points = control_point_errors(run.trajectory, points, m.points_path);
    } catch (const std::exception& e) {
      m.problems.push_back(std::string("TotalErr/AvgErr: ") + e.what());
    }
  }
  if (!m.gt_path.empty()) {
    try {
      const AssociatedPair pair = associate(read_tum(m.gt_path), run.trajectory, 0.01);
      const std::vector<double> errors = ape_translation(pair.ref, pair.est);
      m.ate_rmse = compute_stats(errors).rmse;
      m.final_err = errors.back();
    } catch (const std::exception& e) {
      m.problems.push_back(std::string("ATE: ") + e.what());
    }
  }
  return m;
}

std::string format_metrics_table(const std::vector<RunMetrics>& runs) {
  std::ostringstream o;
  o << "| run | TotalErr [m] | AvgErr [m] | ATE RMSE [m] | final error [m] | median [ms] | p99 [ms] | scans |\n"
    << "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const RunMetrics& m : runs) {
    const double total = m.points ? m.points->total_err : kMissing;
    const double avg = m.points ? m.points->avg_err : kMissing;
    o << "| " << md_text(m.label) << " | " << cell(total) << " | " << cell(avg) << " | "
      << cell(m.ate_rmse.value_or(kMissing)) << " | " << cell(m.final_err.value_or(kMissing)) << " | "
      << cell(m.median_ms, "%.2f") << " | " << cell(m.p99_ms, "%.2f")
      << " | " << m.scans << " |\n";
  }
  bool any_cut = false;
  for (const RunMetrics& m : runs) {
    if (m.points_outside_span == 0) continue;
    if (!any_cut) o << "\nControl points outside a run's time span (cut, not in its TotalErr / AvgErr):\n";
    any_cut = true;
    o << "- " << m.label << ": " << m.points_outside_span << " of " << m.points_read << "\n";
  }
  bool any_problem = false;
  for (const RunMetrics& m : runs) {
    for (const std::string& p : m.problems) {
      if (!any_problem) o << "\nNot computed:\n";
      any_problem = true;
      o << "- " << m.label << ": " << p << "\n";
    }
  }
  return o.str();
}

}  // namespace liuw::eval
