// Trajectory error metrics: APE and RPE (translation part, evo's conventions) and the paper's TotalErr/AvgErr.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "liuw/eval/trajectory.hpp"

namespace liuw::eval {

enum class DeltaUnit { kFrames, kMeters };

/// |p_est_k - p_ref_k| for every associated pair (evo APE, translation part). Sizes must match.
std::vector<double> ape_translation(const Trajectory& ref, const Trajectory& est);

/// evo's consecutive (all_pairs = false) RPE pairs, chosen on `poses`:
/// frames: ids 0, d, 2d, ...; metres: the ids where the path length travelled since the previous id
/// (from index 0) first reaches d; pairs are consecutive ids. Throws EvalError when no pair results.
std::vector<std::pair<std::size_t, std::size_t>> rpe_pairs(const Trajectory& poses, double delta, DeltaUnit unit);

/// RPE translation part: for each pair (i, j) on `est`, |trans((Q_i^-1 Q_j)^-1 (P_i^-1 P_j))|,
/// Q = ref, P = est (the TUM RGB-D benchmark's E_i, evo's RPE.rpe_base).
std::vector<double> rpe_translation(const Trajectory& ref, const Trajectory& est, double delta, DeltaUnit unit);

/// Number of leading poses of `ref` whose path length from its first pose is at most `max_distance` metres
/// (the first pose always counts; a pose at exactly max_distance, up to rounding, too): the segment
/// `liuw eval --max-distance` keeps.
std::size_t poses_within_path_length(const Trajectory& ref, double max_distance);

/// A surveyed control point (e.g. total-station measurement) p_G at time t.
struct ControlPoint {
  double t = 0.0;
  Eigen::Vector3d p_G = Eigen::Vector3d::Zero();
  int line = 0;  ///< line in its file, for error messages
};

/// Reads "t,x,y,z" (header line required) rows. Throws EvalError naming file and line.
std::vector<ControlPoint> read_control_points(const std::string& path);

/// Linear interpolation of the position between the bracketing poses of stamped `traj`.
/// Throws EvalError when t lies outside [first stamp, last stamp].
Eigen::Vector3d interpolate_position(const Trajectory& traj, double t);

/// The paper's TotalErr = sum_i |p_gt_i - p_es_i| and AvgErr = TotalErr / N (Sec. IV-A).
struct ControlPointErrors {
  std::vector<double> errors;  ///< one per control point, in file order
  double total_err = 0.0;
  double avg_err = 0.0;
};

/// Interpolates `est` at every point's time; a point outside the estimate's span is an error naming the
/// point (its index and line in `points_path`), never a silent skip.
ControlPointErrors control_point_errors(const Trajectory& est, const std::vector<ControlPoint>& points,
                                        const std::string& points_path);

}  // namespace liuw::eval
