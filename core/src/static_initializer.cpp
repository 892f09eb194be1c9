#include "liuw/core/static_initializer.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "liuw/core/so3.hpp"

namespace liuw {
namespace {

void set_block_var(StateMat& P, int i, double std) { P.block<3, 3>(i, i) = Eigen::Matrix3d::Identity() * std * std; }

/// The prior of eq. (3) at the start: init stds, and the stds of the extrinsics that are estimated.
/// f_I: the mean specific force at rest (body frame). Roll and pitch come from it, so a horizontal accelerometer
/// bias b (estimated as zero) shows as tilt: R = R_hat Exp(dtheta) with hat(f_I) dtheta = -db_a. The prior keeps
/// that correlation (dtheta_tilt = J db_a, J = hat(f_I) / |f_I|^2), so that standing still, which observes only
/// g x dtheta + db_a, cannot shrink the tilt's variance below the bias's; rot_std beyond accel_bias_std / g is
/// added as independent tilt, yaw_std about f_I.
StateMat initial_covariance(const Config& cfg, const Eigen::Vector3d& f_I) {
  StateMat P = StateMat::Zero();
  const Eigen::Vector3d u = f_I.normalized();
  const Eigen::Matrix3d tilt_plane = Eigen::Matrix3d::Identity() - u * u.transpose();
  const Eigen::Matrix3d J = so3::hat(f_I) / f_I.squaredNorm();
  const double var_b = cfg.init.accel_bias_std * cfg.init.accel_bias_std;
  const double var_tilt_from_bias = var_b / f_I.squaredNorm();
  const double var_tilt_extra = std::max(0.0, cfg.init.rot_std * cfg.init.rot_std - var_tilt_from_bias);
  P.block<3, 3>(idx::kRot, idx::kRot) = var_b * J * J.transpose() + var_tilt_extra * tilt_plane +
                                        cfg.init.yaw_std * cfg.init.yaw_std * u * u.transpose();
  set_block_var(P, idx::kPos, cfg.init.pos_std);
  set_block_var(P, idx::kVel, cfg.init.vel_std);
  set_block_var(P, idx::kBg, cfg.init.gyro_bias_std);
  set_block_var(P, idx::kBa, cfg.init.accel_bias_std);
  P.block<3, 3>(idx::kRot, idx::kBa) = var_b * J;
  P.block<3, 3>(idx::kBa, idx::kRot) = var_b * J.transpose();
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

/// Relative distance of a specific-force magnitude from the configured gravity.
double gravity_offset(double norm, double gravity) { return std::abs(norm - gravity) / gravity; }

}  // namespace

ImuUnitsError::ImuUnitsError(const std::string& what) : std::runtime_error(what) {}

StaticInitializer::StaticInitializer(const Config& config) : cfg_(config) {}

StaticInitializer::Status StaticInitializer::add(const ImuSample& sample) {
  window_.push_back(sample);
  return try_init();
}

double StaticInitializer::choose_accel_scale(double norm_at_rest) {
  const double g = cfg_.imu.gravity, tol = cfg_.imu.gravity_tolerance;
  accel_scale_detected_ = false;
  if (cfg_.imu.accel_scale) return *cfg_.imu.accel_scale;
  if (gravity_offset(norm_at_rest, g) > tol && gravity_offset(norm_at_rest * kStandardGravity, g) <= tol) {
    accel_scale_detected_ = true;  // about 1 at rest: the driver publishes in g
    return kStandardGravity;
  }
  return 1.0;
}

void StaticInitializer::check_gravity(double norm_at_rest, size_t n) const {
  const double scaled = norm_at_rest * accel_scale_;
  const double off = gravity_offset(scaled, cfg_.imu.gravity);
  if (off <= cfg_.imu.gravity_tolerance) return;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "IMU at rest on topics.imu (%s): |accel| = %.4f (mean of %zu samples) x imu.accel_scale %.6g = %.4f "
                "m/s^2 is %.0f %% from imu.gravity %.4g (imu.gravity_tolerance %.0f %%): the accelerometer is "
                "neither in m/s^2 nor in g; set imu.accel_scale, or check the topic and the driver",
                cfg_.topics.imu.c_str(), norm_at_rest, n, accel_scale_, scaled, 100.0 * off, cfg_.imu.gravity,
                100.0 * cfg_.imu.gravity_tolerance);
  throw ImuUnitsError(buf);
}

std::string StaticInitializer::summary() const {
  char buf[160];
  const Eigen::Vector3d& b_g = result_.x.b_g;
  std::snprintf(buf, sizeof buf, " (%.6f) from %zu IMU samples: |g|=%.4f gyro bias=%.3g %.3g %.3g", result_.t,
                samples_used_, gravity_norm_, b_g.x(), b_g.y(), b_g.z());
  return buf;
}

std::string StaticInitializer::units_note() const {
  char buf[200];
  std::snprintf(buf, sizeof buf, "the accelerometer reports in g (|accel| at rest %.4f): every sample is multiplied "
                "by %.5f; set imu.accel_scale: %.5f to say so", gravity_norm_ / accel_scale_, accel_scale_, accel_scale_);
  return buf;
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
  accel_scale_ = choose_accel_scale(acc.norm());
  if (accel_scale_ * std::sqrt(var / n) > cfg_.init.max_accel_std) {  // moving: slide the window
    window_.erase(window_.begin(), window_.begin() + static_cast<long>(window_.size() / 2));
    return Status::kMoving;
  }
  check_gravity(acc.norm(), window_.size());
  acc *= accel_scale_;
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
  result_.P = initial_covariance(cfg_, acc);
  anchor_map_to_start(result_);
  result_.t = window_.back().t;
  last_sample_ = window_.back();
  last_sample_.accel *= accel_scale_;
  samples_used_ = window_.size();
  gravity_norm_ = acc.norm();
  window_.clear();
  return Status::kDone;
}

}  // namespace liuw
