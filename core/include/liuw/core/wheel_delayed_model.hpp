// The wheel's forward speed fused late (beyond the paper; wheel.forward_delay > 0): a sample taken at t_w enters the
// update of the first epoch t_k >= t_w + forward_delay, once the slip detector (wheel_slip.hpp) has seen the seconds
// after it, so that the onset of a slip never reaches the state. The prediction carries the IMU's motion over the
// delay L = t_k - t_w as a preintegration in the body frame at t_w (independent of the attitude it was integrated
// with, which later updates correct):
//   R_w = R_G_I dR,   alpha = alpha_lin - K (b_a - b_a_lin),   v_w = v_G_I - R_w alpha - g L,
//   z = x of R_I_W^T ( R_w^T v_w + (gyro_w - b_g) x p_I_W )                                   (eq. 10-12 at t_w)
// dR = R_G_I(t_k)^T R_G_I(t_w) from the gyro, alpha = integral of R_w^T R(t) (accel - b_a_lin) dt and
// K = integral of R_w^T R(t) dt over [t_w, t_k]. Over seconds a tilt error moves the IMU's velocity by about
// g L dtheta (the -g L term seen through R_w): the delayed speed sees that, and it is what keeps the tilt observable
// while the wheel aids the velocity.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/ieskf.hpp"

namespace liuw {

struct WheelDelayedMeas {
  double speed = 0.0;      ///< measured forward speed divided by the scale [m/s]
  double extra_var = 0.0;  ///< added variance (the scale's uncertainty)
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();  ///< raw gyro at t_w
  Eigen::Matrix3d dR = Eigen::Matrix3d::Identity();  ///< R_G_I(t_k)^T R_G_I(t_w)
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();   ///< specific force integrated in the body frame at t_w [m/s]
  Eigen::Matrix3d K = Eigen::Matrix3d::Zero();       ///< d alpha / d b_a (with the sign flipped) [s]
  double L = 0.0;                                    ///< t_k - t_w [s]
  Eigen::Vector3d b_a_lin = Eigen::Vector3d::Zero(); ///< b_a alpha was integrated with

  /// Extends the preintegration by one epoch of the IMU trajectory: dR_e = R(t_k')^T R(t_k), the velocity change
  /// v(t_k') - v(t_k) = dv_e, R_k' = R(t_k'), over dt, with gravity g.
  void extend(const Eigen::Matrix3d& dR_e, const Eigen::Vector3d& dv_e, const Eigen::Matrix3d& R_next,
              const Eigen::Vector3d& g, double dt);
};

/// The predicted forward speed of the wheel origin at t_w and its Jacobian (1 x 9) over [dtheta_G_I, dv_G_I, db_a].
double predicted_delayed_forward_speed(const State& x, const WheelDelayedMeas& m, Eigen::Matrix<double, 1, 9>* H);

class WheelDelayedModel : public MeasurementModel {
 public:
  WheelDelayedModel(const WheelConfig& config, std::vector<WheelDelayedMeas> meas);
  RowCounts linearize(const State& x, const LinearizeContext& ctx, NormalEquations& ne) override;

 private:
  const WheelConfig& cfg_;
  std::vector<WheelDelayedMeas> meas_;
};

}  // namespace liuw
