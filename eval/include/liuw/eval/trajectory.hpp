// A trajectory of IMU poses in G, read from TUM ("t x y z qx qy qz qw") or KITTI (3x4 row-major) files.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace liuw::eval {

enum class TrajectoryFormat { kTum, kKitti };

/// One pose T_G_I. R_G_I is kept as read (KITTI matrices are not re-orthonormalised, as in evo).
struct Pose {
  Eigen::Matrix3d R_G_I = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_G_I = Eigen::Vector3d::Zero();
};

/// Poses with their times; `stamps` is empty for KITTI files (poses are paired by index).
struct Trajectory {
  std::vector<double> stamps;
  std::vector<Pose> poses;

  bool has_stamps() const { return !stamps.empty(); }
  std::size_t size() const { return poses.size(); }
};

/// Where t falls among a stamped trajectory's stamps: poses i and j (j = i when t is a stamp, else i + 1) and the
/// fraction a from i to j. Empty outside [first stamp, last stamp] or without stamps.
struct Bracket {
  std::size_t i = 0, j = 0;
  double a = 0.0;
};
std::optional<Bracket> bracket(const Trajectory& traj, double t);

/// Relative pose T_a^-1 T_b (evo's lie.relative_se3: the inverse uses the transposed rotation).
Pose relative(const Pose& a, const Pose& b);

/// Reads a TUM file: "#" comments and blank lines skipped, 8 numbers a line, times strictly increasing.
/// Throws EvalError naming file and line on any malformed line, and when fewer than 2 poses are read.
Trajectory read_tum(const std::string& path);

/// Reads a KITTI file: 12 numbers a line (r11 r12 r13 tx r21 ... tz). Same errors as read_tum.
Trajectory read_kitti(const std::string& path);

Trajectory read_trajectory(const std::string& path, TrajectoryFormat format);

/// Positions of all poses as a 3xN matrix.
Eigen::Matrix3Xd positions(const Trajectory& traj);

/// Keeps only the poses (and stamps) at `ids`, in that order (evo's reduce_to_ids).
Trajectory select(const Trajectory& traj, const std::vector<std::size_t>& ids);

}  // namespace liuw::eval
