// Wheel velocity residual with the nonholonomic constraint and lever-arm compensation, eq. (10)-(13):
//   z_W = R_I_W^T ( R_G_I^T v_G_I + omega_I x p_I_W ) + n_W,   NHC: z_W = (v_forward, 0, 0)
// A sample taken at t_w inside the epoch is compensated to the update time t_k like the UWB (see uwb_model.hpp):
// R_G_I(t_w) = R_G_I(t_k) dR_w and v_G_I(t_w) = v_G_I(t_k) + dv_w from the forward propagation, and omega_I is
// the gyro at t_w minus the estimated bias. The measured forward speed is divided by the wheel scale factor
// (wheel_scale.hpp) before use.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/ieskf.hpp"

namespace liuw {

struct WheelMeas {
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< corrected measurement (forward speed / scale, 0, 0)
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();  ///< raw gyro at t_w
  Eigen::Matrix3d dR = Eigen::Matrix3d::Identity();
  Eigen::Vector3d dv = Eigen::Vector3d::Zero();
  Eigen::Vector3d extra_var = Eigen::Vector3d::Zero();  ///< added variance (e.g. from the scale uncertainty)
  bool use_forward = true;  ///< false: the forward row is not fused (a slipping wheel), the NHC rows are
};

/// eq. (12): predicted wheel-frame velocity; Jacobian (3 x 15) over
/// [dtheta_G_I, dv_G_I, db_g, dtheta_I_W, dp_I_W].
Eigen::Vector3d predicted_wheel_velocity(const State& x, const WheelMeas& m, Eigen::Matrix<double, 3, 15>* H);

class WheelModel : public MeasurementModel {
 public:
  WheelModel(const WheelConfig& config, bool estimate_extrinsic, std::vector<WheelMeas> meas);
  RowCounts linearize(const State& x, const LinearizeContext& ctx, NormalEquations& ne) override;
  bool empty() const { return meas_.empty(); }

 private:
  const WheelConfig& cfg_;
  bool estimate_extrinsic_;
  std::vector<WheelMeas> meas_;
};

}  // namespace liuw
