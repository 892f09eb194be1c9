// Filter consistency against ground truth (as OpenVINS' ov_eval checks it): does the reported pose covariance cover
// the real error? Per scan of `liuw run`'s scans.csv (pose and the 6x6 pose covariance: var_* and cov_* columns),
// the error against the ground truth interpolated at the scan's time, on nine axes: along the roadway, lateral and
// vertical (from the ground truth's heading), the body-frame rotation error Log(R_gt^T R_est) as roll, pitch, yaw,
// and (the simplest check anyone can run) the position error along G's own x, y, z. Per axis: the share of scans
// with |e| <= 3 sigma and RMS(e / sigma) (1 for a consistent filter, < 1/3 when sigma is inflated more than 3x, > 1
// when overconfident); and the pose NEES e^T P^-1 e (6 dof, consistent mean 6) and the position NEES (3 dof, mean 3).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "liuw/eval/trajectory.hpp"

namespace liuw::eval {

/// The nine axes, in this order: the roadway's (from the ground truth's heading), the body-frame rotation, G's.
constexpr std::array<const char*, 9> kConsistencyAxes = {"along", "lateral", "vertical", "roll", "pitch",
                                                         "yaw",   "x",       "y",        "z"};
/// Whether axis k is a rotation (rad) rather than a position (m).
constexpr bool is_rotation_axis(std::size_t k) { return k >= 3 && k < 6; }

/// One scan: its time, mode, error and sigma per axis, and the NEES.
struct ScanConsistency {
  double t = 0.0;
  std::string mode;
  std::array<double, 9> error{};  ///< [m] for along/lateral/vertical and x/y/z, [rad] for roll/pitch/yaw
  std::array<double, 9> sigma{};
  double nees_pose = 0.0, nees_position = 0.0;
  double distance = 0.0;     ///< ground-truth path length from the ground truth's start to t [m]
  /// The scan's LiDAR translation information along the roadway, u^T I u (scans.csv info_* columns) [1/m^2];
  /// NaN when the file has no info_* columns.
  double info_along = 0.0;
};

/// A run of consecutive scans [begin, end] (times and ground-truth distances of its first and last scan).
struct ScanInterval {
  double t_begin = 0.0, t_end = 0.0;
  double s_begin = 0.0, s_end = 0.0;
};

/// Where LIW is entered and left, beside where the scans' along-roadway LiDAR information falls below its
/// structured-roadway level by `factor` (the level: the 90th percentile over the run's registered scans).
struct InformationDrops {
  double reference = 0.0;             ///< the structured-roadway level [1/m^2]
  double factor = 10.0;
  std::vector<ScanInterval> low_info; ///< runs of at least min_scans scans below reference / factor
  std::vector<ScanInterval> liw;      ///< runs of LIW mode
};

struct AxisConsistency {
  std::size_t n = 0;
  std::size_t within_3sigma = 0;
  double sum_sq_normalized = 0.0;  ///< sum (e / sigma)^2
  double max_abs_error = 0.0;
  double share_within_3sigma() const { return n ? double(within_3sigma) / double(n) : 0.0; }
  double rms_normalized() const;
};

struct ConsistencyResult {
  std::array<AxisConsistency, 9> axes;  ///< in the order of kConsistencyAxes
  std::vector<ScanConsistency> scans;
  double nees_pose_mean = 0.0, nees_pose_median = 0.0;
  double nees_position_mean = 0.0, nees_position_median = 0.0;
  InformationDrops drops;   ///< empty for a pooled result or without info_* columns
  std::size_t skipped = 0;  ///< scans outside the ground truth's span, or with a covariance that is not positive definite
};

/// Whether the header of `scans_path` has the full pose covariance (var_* and cov_* of liuw run; folders of older
/// versions lack it). Throws EvalError when the file cannot be read.
bool has_pose_covariance(const std::string& scans_path);

/// Reads the scans of `scans_path` and evaluates them against the TUM ground truth `gt` (interpolated: linear
/// position, slerp rotation). Rows with mode INIT are skipped. Throws EvalError naming file and line on bad input,
/// and when no scan can be evaluated.
ConsistencyResult evaluate_consistency(const std::string& scans_path, const Trajectory& gt);

/// The low-information and LIW intervals of one run's scans (in time order); `min_scans` consecutive scans make a
/// low-information run, shorter dips are ignored.
InformationDrops information_drops(const std::vector<ScanConsistency>& scans, double factor = 10.0,
                                   std::size_t min_scans = 3);

/// The pooled result of several runs (e.g. several seeds): scans and per-axis counts added.
ConsistencyResult pool(const std::vector<ConsistencyResult>& runs);

/// A table of the nine axes and the NEES.
std::string format_consistency(const ConsistencyResult& result);
/// {"axes": {"along": {"n", "within_3sigma", "share_within_3sigma", "rms_normalized", "max_abs_error"}, ...},
///  "nees_pose_mean", ...}
std::string consistency_json(const ConsistencyResult& result);
/// One row per scan: t, mode, then e and sigma per axis, nees_pose, nees_position (for plots).
void write_consistency_csv(const ConsistencyResult& result, const std::string& path);

}  // namespace liuw::eval
