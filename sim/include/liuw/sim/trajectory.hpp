// The vehicle's true motion: a C2 curve given analytically, so that velocity, acceleration, angular velocity and
// angular acceleration are exact derivatives (the IMU and wheel models read them; nothing is finite-differenced).
//
// The wheel-frame origin W (axle centre) drives along a horizontal path of arc length u whose curvature kappa(u)
// follows the tunnel's segments with smooth ramps, at height z(u) over a floor of grade g(u); its heading is the
// path tangent (so the non-holonomic constraint holds at W), pitch follows the grade, and small roll/pitch bumps
// are functions of u. The time law u(t) stands still, ramps up smoothly, cruises and ramps down.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "liuw/sim/scenario.hpp"
#include "liuw/sim/smooth_steps.hpp"

namespace liuw::sim {

/// The true kinematic state at one time, in the body frame I (IMU) and the wheel frame W.
struct TrueState {
  double t = 0.0;           ///< relative to the scenario start [s]
  double u = 0.0;           ///< distance travelled by W (horizontal arc length) [m]
  double u_dot = 0.0;       ///< [m/s]
  Eigen::Vector3d p_G_I, v_G_I, a_G_I;  ///< IMU position, velocity, acceleration in G
  Eigen::Matrix3d R_G_I;
  Eigen::Vector3d w_I;      ///< angular velocity of I w.r.t. G, in I [rad/s]
  Eigen::Vector3d p_G_W, v_G_W;
  Eigen::Matrix3d R_G_W;
  Eigen::Vector3d w_W;      ///< angular velocity in W [rad/s]
};

class Trajectory {
 public:
  /// Builds the drive of `scenario` (centreline from its tunnel, start from motion.p_G_I, T_I_W from the wheel).
  explicit Trajectory(const Scenario& scenario);

  TrueState state(double t) const;
  /// Duration of the whole drive (standing, ramps, cruise, standing) [s].
  double duration() const { return duration_; }
  /// Centreline arc length of W at the start (on the first segment) [m].
  double start_arc_length() const { return s_start_; }
  /// Time at which W has travelled distance d (inverse of the time law; d clamped to [0, travel]).
  double time_at_distance(double d) const;

 private:
  struct PathPoint {
    Eigen::Vector2d xy;
    double psi;
  };
  void build_profiles(const Scenario& scenario);
  void build_table();
  void time_law(double t, double& u, double& ud, double& udd) const;
  PathPoint path(double u) const;

  SmoothSteps kappa_{0.0}, grade_{0.0};
  double psi0_ = 0.0, z0_ = 0.0, s_start_ = 0.0;
  Eigen::Vector2d xy0_ = Eigen::Vector2d::Zero();
  double table_step_ = 0.05, table_length_ = 0.0;
  std::vector<Eigen::Vector2d> table_;
  double roll_amp_ = 0.0, pitch_amp_ = 0.0, wavelength_ = 1.0;
  double speed_ = 0.3, t_ramp_ = 3.0, t_still_ = 0.0, t_cruise_ = 0.0, travel_ = 0.0, duration_ = 0.0;
  Eigen::Matrix3d R_I_W_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_I_W_ = Eigen::Vector3d::Zero();
};

}  // namespace liuw::sim
