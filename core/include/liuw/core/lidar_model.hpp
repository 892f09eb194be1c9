// Point-to-plane LiDAR residuals, eq. (14): r_j = u_j^T (T_G_I T_I_L p_L_j - q_j), against planes fitted to the
// k nearest map neighbours of each deskewed point.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/ieskf.hpp"
#include "liuw/core/voxel_map.hpp"

namespace liuw {

/// A plane n^T x + d = 0 with |n| = 1.
struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  double spread = 0.0;  ///< the largest distance of a fitted neighbour to the plane [m]
};

/// Fits a plane to points by PCA (centroid + smallest eigenvector); false if any point is farther than
/// `threshold` from it or fewer than 3 points are given. Sets plane.spread, the largest distance of a point to it.
bool fit_plane(const Eigen::Vector3f* pts, int n, double threshold, Plane& plane);

/// eq. (14) for one point: residual h = n^T (R_G_I (R_I_L p_L + p_I_L) + p_G_I) + d and its Jacobian
/// w.r.t. [dtheta_G_I, dp_G_I, dtheta_I_L, dp_I_L] (1 x 12).
double point_to_plane(const State& x, const Eigen::Vector3d& p_L, const Plane& plane,
                      Eigen::Matrix<double, 1, 12>* H);

class LidarModel : public MeasurementModel {
 public:
  /// `config` and `map` must outlive the model.
  LidarModel(const LidarConfig& config, const VoxelMap& map, bool estimate_extrinsic, int threads);
  /// The scan to register: deskewed, downsampled points in L at the scan end time, owned by the model (the caller
  /// fills this buffer in place, so that its capacity is reused from scan to scan).
  std::vector<Eigen::Vector3f>& points_L() { return points_L_; }
  const std::vector<Eigen::Vector3f>& points_L() const { return points_L_; }
  /// In LIW mode (beyond the paper): remove the LiDAR's translation information along the degenerate direction
  /// d_G (unit, in G), so that noise-fitted plane normals in a featureless tunnel cannot pull against the wheel.
  /// A zero vector disables the projection.
  void set_degenerate_direction(const Eigen::Vector3d& d_G) { degenerate_dir_ = d_G; }
  /// Rows used: matched planes (fewer than min_matches: none are added); rejected: points without a plane.
  /// The rows are the pose in the map (T_M_I = T_M_G T_G_I), so they constrain the pose relative to the map anchor.
  RowCounts linearize(const State& x, const LinearizeContext& ctx, NormalEquations& ne) override;
  /// The LiDAR's information on the pose in the map, [dtheta (body), dp_M], of the last linearisation, before the
  /// LIW projection and without the planes' spread weight (lidar.plane_spread_factor; the robust kernel's weight is
  /// taken at the residual over the row's own std), which the degeneracy measure and the map drift read (zero when
  /// fewer than min_matches planes matched).
  const Eigen::Matrix<double, 6, 6>& information() const { return information_; }
  /// x with its pose expressed in the map frame M (T_M_I), the frame the map's points are stored in.
  static State pose_in_map(const State& x);
  /// Iterate again when the last linearisation was the first iteration's (its wide Cauchy weight is not the
  /// configured kernel, so a step below convergence_eps there is not convergence of the MAP problem), and
  /// re-associate when the pose moved more than 1 cm / 0.05 deg since the last association.
  bool wants_another_iteration(const State& x, const LinearizeContext& ctx) override;

 private:
  void associate(const State& x);
  void add_to_state(const State& x, const Eigen::Matrix<double, 12, 12>& A_e, const Eigen::Matrix<double, 12, 1>& b_e,
                    double cost, int rows, NormalEquations& ne) const;
  const LidarConfig& cfg_;
  const VoxelMap& map_;
  bool estimate_extrinsic_;
  int threads_;
  std::vector<Eigen::Vector3f> points_L_;
  std::vector<Plane> planes_;
  std::vector<char> valid_;
  /// With threads: each point's row, computed in parallel and summed in point order.
  struct Row {
    Eigen::Matrix<double, 1, 12> H;
    double r = 0.0, wi = 0.0, wg = 0.0;  ///< wg: the weight without the plane's spread
    bool used = false;
  };
  std::vector<Row> rows_;
  bool search_next_ = true;
  Eigen::Matrix3d R_assoc_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_assoc_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d degenerate_dir_ = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> information_ = Eigen::Matrix<double, 6, 6>::Zero();
};

}  // namespace liuw
