#include "liuw/eval/trajectory.hpp"

#include <Eigen/Geometry>
#include <algorithm>

#include "liuw/eval/eval_error.hpp"
#include "liuw/eval/text_lines.hpp"

namespace liuw::eval {
namespace {

/// Reads every non-comment line of `path` as exactly `count` whitespace-separated numbers.
template <typename OnRow>
void read_rows(const std::string& path, std::size_t count, const char* format_name, OnRow on_row) {
  std::ifstream in = open_input(path, std::string(format_name) + " trajectory");
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string text = trim(line);
    if (text.empty() || text[0] == '#') continue;
    const auto tokens = split(text, " \t,", true);
    if (tokens.size() != count) {
      throw EvalError(where(path, line_no, std::string("expected ") + std::to_string(count) + " numbers (" +
                                               format_name + " format), got " + std::to_string(tokens.size())));
    }
    std::vector<double> values(count);
    for (std::size_t i = 0; i < count; ++i) {
      values[i] = parse_number(tokens[i], path, line_no, "column " + std::to_string(i + 1));
    }
    on_row(values, line_no);
  }
}

void require_two_poses(const Trajectory& traj, const std::string& path) {
  if (traj.size() < 2) {
    throw EvalError(where(path, 0, "needs at least 2 poses, found " + std::to_string(traj.size())));
  }
}

}  // namespace

Pose relative(const Pose& a, const Pose& b) {
  Pose rel;
  rel.R_G_I = a.R_G_I.transpose() * b.R_G_I;
  rel.p_G_I = a.R_G_I.transpose() * (b.p_G_I - a.p_G_I);
  return rel;
}

Trajectory read_tum(const std::string& path) {
  Trajectory traj;
  read_rows(path, 8, "TUM", [&](const std::vector<double>& v, int line_no) {
    if (!traj.stamps.empty() && v[0] <= traj.stamps.back()) {
      throw EvalError(where(path, line_no, "time " + std::to_string(v[0]) + " is not after the previous one"));
    }
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // file order qx qy qz qw
    if (q.norm() < 1e-9) throw EvalError(where(path, line_no, "quaternion has zero norm"));
    Pose pose;
    pose.R_G_I = q.normalized().toRotationMatrix();
    pose.p_G_I = Eigen::Vector3d(v[1], v[2], v[3]);
    traj.stamps.push_back(v[0]);
    traj.poses.push_back(pose);
  });
  require_two_poses(traj, path);
  return traj;
}

Trajectory read_kitti(const std::string& path) {
  Trajectory traj;
  read_rows(path, 12, "KITTI", [&](const std::vector<double>& v, int /*line_no*/) {
    Pose pose;
    pose.R_G_I << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    pose.p_G_I = Eigen::Vector3d(v[3], v[7], v[11]);
    traj.poses.push_back(pose);
  });
  require_two_poses(traj, path);
  return traj;
}

Trajectory read_trajectory(const std::string& path, TrajectoryFormat format) {
  return format == TrajectoryFormat::kTum ? read_tum(path) : read_kitti(path);
}

Eigen::Matrix3Xd positions(const Trajectory& traj) {
  Eigen::Matrix3Xd xyz(3, static_cast<Eigen::Index>(traj.size()));
  for (std::size_t i = 0; i < traj.size(); ++i) xyz.col(static_cast<Eigen::Index>(i)) = traj.poses[i].p_G_I;
  return xyz;
}

Trajectory select(const Trajectory& traj, const std::vector<std::size_t>& ids) {
  Trajectory out;
  for (std::size_t id : ids) {
    out.poses.push_back(traj.poses.at(id));
    if (traj.has_stamps()) out.stamps.push_back(traj.stamps.at(id));
  }
  return out;
}

std::optional<Bracket> bracket(const Trajectory& traj, double t) {
  const auto& s = traj.stamps;
  if (s.empty() || !(t >= s.front() && t <= s.back())) return std::nullopt;
  const auto j = static_cast<std::size_t>(std::lower_bound(s.begin(), s.end(), t) - s.begin());
  if (s[j] == t) return Bracket{j, j, 0.0};
  return Bracket{j - 1, j, (t - s[j - 1]) / (s[j] - s[j - 1])};
}

}  // namespace liuw::eval
