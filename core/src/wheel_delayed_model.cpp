#include "liuw/core/wheel_delayed_model.hpp"

#include "liuw/core/so3.hpp"

namespace liuw {

void WheelDelayedMeas::extend(const Eigen::Matrix3d& dR_e, const Eigen::Vector3d& dv_e, const Eigen::Matrix3d& R_next,
                              const Eigen::Vector3d& g, double dt) {
  // In the body frame at the epoch's start: the specific force integrated, R_k^T (v_k' - v_k - g dt), and the
  // rotation integrated (trapezoid); then into the frame at t_w with R_w^T R_k = dR^T.
  const Eigen::Matrix3d R_start = R_next * dR_e;
  const Eigen::Vector3d beta = R_start.transpose() * (dv_e - g * dt);
  alpha += dR.transpose() * beta;
  K += dR.transpose() * (0.5 * dt * (Eigen::Matrix3d::Identity() + dR_e.transpose()));
  dR = dR_e * dR;
  L += dt;
}

double predicted_delayed_forward_speed(const State& x, const WheelDelayedMeas& m, Eigen::Matrix<double, 1, 9>* H) {
  const Eigen::Matrix3d Rw = x.R_G_I * m.dR;
  const Eigen::Vector3d alpha = m.alpha - m.K * (x.b_a - m.b_a_lin);
  const Eigen::Vector3d omega = m.gyro - x.b_g;
  // R_w^T v_w with v_w = v - R_w alpha - g L
  const Eigen::Vector3d y = Rw.transpose() * (x.v_G_I - x.g_G * m.L) - alpha + omega.cross(x.p_I_W);
  const Eigen::RowVector3d e = x.R_I_W.col(0).transpose();  // x of R_I_W^T (.)
  if (H) {
    H->block<1, 3>(0, 0) = e * m.dR.transpose() * so3::hat(x.R_G_I.transpose() * (x.v_G_I - x.g_G * m.L));
    H->block<1, 3>(0, 3) = e * Rw.transpose();
    H->block<1, 3>(0, 6) = e * m.K;
  }
  return e * y;
}

WheelDelayedModel::WheelDelayedModel(const WheelConfig& config, std::vector<WheelDelayedMeas> meas)
    : cfg_(config), meas_(std::move(meas)) {}

RowCounts WheelDelayedModel::linearize(const State& x, const LinearizeContext&, NormalEquations& ne) {
  const BlockList cols{idx::kRot, idx::kVel, idx::kBa};
  for (const WheelDelayedMeas& m : meas_) {
    Eigen::Matrix<double, 1, 9> H;
    const double r = m.speed - predicted_delayed_forward_speed(x, m, &H);
    const double w = 1.0 / (cfg_.noise_std.x() * cfg_.noise_std.x() + m.extra_var);
    ne.add(H, Eigen::Matrix<double, 1, 1>(r), Eigen::Matrix<double, 1, 1>(w), cols);
  }
  return {static_cast<int>(meas_.size()), 0};
}

}  // namespace liuw
