#include "liuw/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "liuw/eval/eval_error.hpp"
#include "liuw/eval/text_lines.hpp"

namespace liuw::eval {
namespace {

std::vector<std::size_t> ids_by_frames(std::size_t n, double delta) {
  if (delta < 1.0 || std::floor(delta) != delta) {
    throw EvalError("RPE delta in frames must be a positive integer, got " + std::to_string(delta));
  }
  std::vector<std::size_t> ids;
  for (std::size_t i = 0; i < n; i += static_cast<std::size_t>(delta)) ids.push_back(i);
  return ids;
}

/// evo's filters.filter_pairs_by_path with all_pairs = false.
std::vector<std::size_t> ids_by_path(const Trajectory& traj, double delta) {
  if (!(delta > 0.0)) throw EvalError("RPE delta in metres must be positive, got " + std::to_string(delta));
  std::vector<std::size_t> ids;
  double path = 0.0;
  for (std::size_t i = 0; i < traj.size(); ++i) {
    if (i > 0) path += (traj.poses[i].p_G_I - traj.poses[i - 1].p_G_I).norm();
    if (path >= delta) {
      ids.push_back(i);
      path = 0.0;
    }
  }
  return ids;
}

}  // namespace

std::size_t poses_within_path_length(const Trajectory& ref, double max_distance) {
  if (ref.size() == 0) return 0;
  double path = 0.0;
  for (std::size_t i = 1; i < ref.size(); ++i) {
    path += (ref.poses[i].p_G_I - ref.poses[i - 1].p_G_I).norm();
    if (path > max_distance * (1.0 + 1e-12) + 1e-12) return i;  // a pose exactly at D counts, despite rounding
  }
  return ref.size();
}

std::vector<double> ape_translation(const Trajectory& ref, const Trajectory& est) {
  if (ref.size() != est.size()) throw EvalError("APE needs paired trajectories of equal size");
  std::vector<double> errors(ref.size());
  for (std::size_t k = 0; k < ref.size(); ++k) errors[k] = (est.poses[k].p_G_I - ref.poses[k].p_G_I).norm();
  return errors;
}

std::vector<std::pair<std::size_t, std::size_t>> rpe_pairs(const Trajectory& poses, double delta, DeltaUnit unit) {
  const std::vector<std::size_t> ids =
      unit == DeltaUnit::kFrames ? ids_by_frames(poses.size(), delta) : ids_by_path(poses, delta);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t k = 1; k < ids.size(); ++k) pairs.emplace_back(ids[k - 1], ids[k]);
  if (pairs.empty()) {
    std::ostringstream msg;
    msg << "RPE delta = " << delta << (unit == DeltaUnit::kFrames ? " frames" : " m")
        << " gives no pose pair among " << poses.size() << " poses: use a smaller delta";
    throw EvalError(msg.str());
  }
  return pairs;
}

std::vector<double> rpe_translation(const Trajectory& ref, const Trajectory& est, double delta, DeltaUnit unit) {
  if (ref.size() != est.size()) throw EvalError("RPE needs paired trajectories of equal size");
  std::vector<double> errors;
  for (const auto& [i, j] : rpe_pairs(est, delta, unit)) {
    const Pose Q_rel = relative(ref.poses[i], ref.poses[j]);
    const Pose P_rel = relative(est.poses[i], est.poses[j]);
    errors.push_back(relative(Q_rel, P_rel).p_G_I.norm());
  }
  return errors;
}

std::vector<ControlPoint> read_control_points(const std::string& path) {
  std::ifstream in = open_input(path, "control points");
  std::string line;
  int line_no = 0;
  std::vector<ControlPoint> points;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string text = trim(line);
    if (text.empty() || text[0] == '#') continue;
    const auto fields = split(text, ",", false);
    if (!header_seen) {
      header_seen = true;
      if (fields.size() != 4 || trim(fields[0]) != "t" || trim(fields[1]) != "x" || trim(fields[2]) != "y" ||
          trim(fields[3]) != "z") {
        throw EvalError(where(path, line_no, "expected the header 't,x,y,z', got '" + text + "'"));
      }
      continue;
    }
    if (fields.size() != 4) {
      throw EvalError(where(path, line_no, "expected 4 comma-separated fields t,x,y,z, got " +
                                               std::to_string(fields.size())));
    }
    ControlPoint p;
    p.t = parse_number(fields[0], path, line_no, "t");
    p.p_G = Eigen::Vector3d(parse_number(fields[1], path, line_no, "x"), parse_number(fields[2], path, line_no, "y"),
                            parse_number(fields[3], path, line_no, "z"));
    p.line = line_no;
    points.push_back(p);
  }
  if (points.empty()) throw EvalError(where(path, 0, "no control points (only a header or empty file)"));
  return points;
}

Eigen::Vector3d interpolate_position(const Trajectory& traj, double t) {
  if (!traj.has_stamps()) throw EvalError("interpolation at a time needs a stamped (TUM) trajectory");
  const std::optional<Bracket> b = bracket(traj, t);
  if (!b) {
    std::ostringstream msg;
    msg << "time " << t << " s is outside the estimate's span " << traj.stamps.front() << ".." << traj.stamps.back()
        << " s";
    throw EvalError(msg.str());
  }
  return (1.0 - b->a) * traj.poses[b->i].p_G_I + b->a * traj.poses[b->j].p_G_I;
}

ControlPointErrors control_point_errors(const Trajectory& est, const std::vector<ControlPoint>& points,
                                        const std::string& points_path) {
  if (points.empty()) throw EvalError(where(points_path, 0, "no control points"));
  ControlPointErrors out;
  for (std::size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector3d p_es;
    try {
      p_es = interpolate_position(est, points[i].t);
    } catch (const EvalError& e) {
      throw EvalError(where(points_path, points[i].line, "control point " + std::to_string(i + 1) + ": " + e.what()));
    }
    out.errors.push_back((points[i].p_G - p_es).norm());
    out.total_err += out.errors.back();
  }
  out.avg_err = out.total_err / static_cast<double>(points.size());
  return out;
}

}  // namespace liuw::eval
