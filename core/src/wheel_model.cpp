#include "liuw/core/wheel_model.hpp"

#include "liuw/core/so3.hpp"

namespace liuw {

Eigen::Vector3d predicted_wheel_velocity(const State& x, const WheelMeas& m, Eigen::Matrix<double, 3, 15>* H) {
  const Eigen::Matrix3d Rw = x.R_G_I * m.dR;          // R_G_I at t_w
  const Eigen::Vector3d v = x.v_G_I + m.dv;            // v_G_I at t_w
  const Eigen::Vector3d w = m.gyro - x.b_g;            // omega_I at t_w
  const Eigen::Vector3d v_I = Rw.transpose() * v;      // eq. (11)
  const Eigen::Vector3d y = v_I + w.cross(x.p_I_W);    // IMU-frame velocity of the wheel origin, eq. (10)
  const Eigen::Matrix3d RiwT = x.R_I_W.transpose();
  if (H) {
    H->block<3, 3>(0, 0) = RiwT * so3::hat(v_I) * m.dR.transpose();  // dtheta_G_I
    H->block<3, 3>(0, 3) = RiwT * Rw.transpose();                    // dv_G_I
    H->block<3, 3>(0, 6) = RiwT * so3::hat(x.p_I_W);                 // db_g
    H->block<3, 3>(0, 9) = so3::hat(RiwT * y);                       // dtheta_I_W
    H->block<3, 3>(0, 12) = RiwT * so3::hat(w);                      // dp_I_W
  }
  return RiwT * y;  // eq. (12)
}

WheelModel::WheelModel(const WheelConfig& config, bool estimate_extrinsic, std::vector<WheelMeas> meas)
    : cfg_(config), estimate_extrinsic_(estimate_extrinsic), meas_(std::move(meas)) {}

RowCounts WheelModel::linearize(const State& x, const LinearizeContext&, NormalEquations& ne) {
  const int nc = estimate_extrinsic_ ? 15 : 9;
  const BlockList cols = BlockList{idx::kRot, idx::kVel, idx::kBg, idx::kRotIW, idx::kPosIW}.prefix(nc / 3);
  for (const auto& m : meas_) {
    Eigen::Matrix<double, 3, 15> H;
    const Eigen::Vector3d r = m.v_W - predicted_wheel_velocity(x, m, &H);  // eq. (13)
    const Eigen::Vector3d var = cfg_.noise_std.cwiseProduct(cfg_.noise_std) + m.extra_var;
    Eigen::Matrix3d W = var.cwiseInverse().asDiagonal();
    if (!m.use_forward) W(0, 0) = 0.0;
    ne.add(H.leftCols(nc), r, W, cols);  // a view of H, no copy
  }
  return {static_cast<int>(meas_.size()), 0};
}

}  // namespace liuw
