#include "liuw/core/static_initializer.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "liuw/core/so3.hpp"

namespace liuw {
namespace {

void set_block_var(StateMat& P, int i, double std) { P.block<3, 3>(i, i) = Eigen::Matrix3d::Identity() * std * std; }

/// The prior of eq. (3) at the start: init stds, and the stds of the extrinsics that are estimated.
StateMat initial_covariance(const Config& cfg) {
  StateMat P = StateMat::Zero();
  set_block_var(P, idx::kRot, cfg.init.rot_std);
  P(idx::kRot + 2, idx::kRot + 2) = cfg.init.yaw_std * cfg.init.yaw_std;
  set_block_var(P, idx::kPos, cfg.init.pos_std);
  set_block_var(P, idx::kVel, cfg.init.vel_std);
  set_block_var(P, idx::kBg, cfg.init.gyro_bias_std);
  set_block_var(P, idx::kBa, cfg.init.accel_bias_std);
  set_block_var(P, idx::kGrav, cfg.init.gravity_std);
  if (cfg.T_I_L.estimate) {
    set_block_var(P, idx::kRotIL, cfg.T_I_L.rot_std);
    set_block_var(P, idx::kPosIL, cfg.T_I_L.pos_std);
  }
  if (cfg.T_I_U.estimate) set_block_var(P, idx::kPosIU, cfg.T_I_U.pos_std);
  if (cfg.T_I_W.estimate) {
    set_block_var(P, idx::kRotIW, cfg.T_I_W.rot_std);
    set_block_var(P, idx::kPosIW, cfg.T_I_W.pos_std);
  }
  return P;
}

/// The map will be built from the first scan at the start pose, so its anchor error is the start pose's error: with
/// the reference at the start, dtheta_G_M = R_G_I dtheta_G_I and dp_G_M = dp_G_I (fully correlated).
void anchor_map_to_start(FilterState& b) {
  b.x.R_G_M.setIdentity();
  b.x.p_G_M.setZero();
  b.x.p_G_ref = b.x.p_G_I;
  Eigen::Matrix<double, 6, kStateDim> G = Eigen::Matrix<double, 6, kStateDim>::Zero();
  G.block<3, 3>(0, idx::kRot) = b.x.R_G_I;
  G.block<3, 3>(3, idx::kPos).setIdentity();
  const Eigen::Matrix<double, 6, kStateDim> cross = G * b.P;
  b.P.middleRows<6>(idx::kRotGM) = cross;
  b.P.middleCols<6>(idx::kRotGM) = cross.transpose();
  b.P.block<6, 6>(idx::kRotGM, idx::kRotGM) = cross * G.transpose();
}

}  // namespace

StaticInitializer::StaticInitializer(const Config& config) : cfg_(config) {}

StaticInitializer::Status StaticInitializer::add(const ImuSample& sample) {
  window_.push_back(sample);
  return try_init();
}

StaticInitializer::Status StaticInitializer::try_init() {
  if (window_.size() < 2 || window_.back().t - window_.front().t < cfg_.init.stationary_time) return Status::kWaiting;
  Eigen::Vector3d acc = Eigen::Vector3d::Zero(), gyr = Eigen::Vector3d::Zero();
  for (const auto& s : window_) {
    acc += s.accel;
    gyr += s.gyro;
  }
  const double n = static_cast<double>(window_.size());
  acc /= n;
  gyr /= n;
  double var = 0.0;
  for (const auto& s : window_) var += std::pow(s.accel.norm() - acc.norm(), 2);
  if (std::sqrt(var / n) > cfg_.init.max_accel_std) {  // moving: slide the window
    window_.erase(window_.begin(), window_.begin() + static_cast<long>(window_.size() / 2));
    return Status::kMoving;
  }
  State& x = result_.x;
  // Roll and pitch from gravity: R_G_I maps the measured specific force direction to +z of G.
  const Eigen::Vector3d z_I = acc.normalized();
  const Eigen::Matrix3d R_tilt = Eigen::Quaterniond::FromTwoVectors(z_I, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Yaw from the configuration (the surveyed start heading).
  const Eigen::Vector3d x_G = R_tilt.col(0);
  const double yaw_now = std::atan2(x_G.y(), x_G.x());
  const double yaw = cfg_.init.yaw_deg.value_or(0.0) * M_PI / 180.0;
  x.R_G_I = so3::Exp(Eigen::Vector3d(0, 0, yaw - yaw_now)) * R_tilt;
  x.p_G_I = cfg_.init.p_G_I.value_or(Eigen::Vector3d::Zero());
  x.v_G_I.setZero();
  x.b_g = gyr;
  x.b_a = acc - z_I * cfg_.imu.gravity;  // the part of the mean specific force that is not gravity
  x.g_G = Eigen::Vector3d(0, 0, -cfg_.imu.gravity);
  x.R_I_L = cfg_.T_I_L.q_I_X.toRotationMatrix();
  x.p_I_L = cfg_.T_I_L.p_I_X;
  x.R_I_U = cfg_.T_I_U.q_I_X.toRotationMatrix();
  x.p_I_U = cfg_.T_I_U.p_I_X;
  x.R_I_W = cfg_.T_I_W.q_I_X.toRotationMatrix();
  x.p_I_W = cfg_.T_I_W.p_I_X;
  result_.P = initial_covariance(cfg_);
  anchor_map_to_start(result_);
  result_.t = window_.back().t;
  last_sample_ = window_.back();
  samples_used_ = window_.size();
  gravity_norm_ = acc.norm();
  window_.clear();
  return Status::kDone;
}

}  // namespace liuw
