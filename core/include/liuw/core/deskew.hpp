// The IMU trajectory over one epoch (recorded during forward propagation) and FAST-LIO2's backward propagation:
// every point is moved to the scan end time t_k with the IMU motion, so that the scan can be treated as taken at
// once at t_k (section V-C). The same relative poses compensate UWB and wheel samples to t_k.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "liuw/core/state.hpp"
#include "liuw/core/types.hpp"

namespace liuw {

/// State at the start of one propagation step and the constant inputs of that step.
struct TrajectorySample {
  double t = 0.0;
  Eigen::Matrix3d R_G_I = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_G_I = Eigen::Vector3d::Zero(), v_G_I = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_I = Eigen::Vector3d::Zero();  ///< bias-corrected angular rate of the step
  Eigen::Vector3d a_G = Eigen::Vector3d::Zero();      ///< acceleration in G of the step
};

class ImuTrajectory {
 public:
  void clear() { samples_.clear(); }
  void push(const TrajectorySample& s) { samples_.push_back(s); }
  bool empty() const { return samples_.empty(); }
  /// Pose and velocity at t (extrapolated with the first/last step outside the recorded span).
  void at(double t, Eigen::Matrix3d& R, Eigen::Vector3d& p, Eigen::Vector3d& v) const;
  /// T_G_I(t_ref)^{-1} T_G_I(t): rotation dR and translation dp in I(t_ref); dv = v(t) - v(t_ref) in G.
  void relative(double t_ref, double t, Eigen::Matrix3d& dR, Eigen::Vector3d& dp, Eigen::Vector3d& dv) const;
  const std::vector<TrajectorySample>& samples() const { return samples_; }

 private:
  std::vector<TrajectorySample> samples_;
};

/// Moves each point (in L at its own time t_start + dt) into L at t_end using the IMU trajectory and the
/// extrinsic T_I_L: p_L_end = T_I_L^{-1} T_G_I(t_end)^{-1} T_G_I(t) T_I_L p_L. Writes into `points_L_end`
/// (resized to points.size(); its capacity is reused). With threads != 1 the points are split over threads
/// (as parallel_for; the result does not depend on the thread count).
void deskew(const std::vector<LidarPoint>& points, double t_start, double t_end, const ImuTrajectory& trajectory,
            const Eigen::Matrix3d& R_I_L, const Eigen::Vector3d& p_I_L, std::vector<Eigen::Vector3f>& points_L_end,
            int threads = 1);
/// The same, returned by value.
std::vector<Eigen::Vector3f> deskew(const std::vector<LidarPoint>& points, double t_start, double t_end,
                                    const ImuTrajectory& trajectory, const Eigen::Matrix3d& R_I_L,
                                    const Eigen::Vector3d& p_I_L);

}  // namespace liuw
