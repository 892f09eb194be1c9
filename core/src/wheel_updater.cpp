#include "liuw/core/wheel_updater.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "liuw/core/so3.hpp"

namespace liuw {
namespace {

/// The raw gyro at t: the bias-corrected rate of the propagation step containing t plus the bias it was
/// corrected with.
Eigen::Vector3d gyro_at(const ImuTrajectory& traj, double t, const Eigen::Vector3d& b_g) {
  const auto& ss = traj.samples();
  auto it = std::upper_bound(ss.begin(), ss.end(), t, [](double tt, const TrajectorySample& s) { return tt < s.t; });
  const TrajectorySample& s = (it == ss.begin()) ? *it : *(it - 1);
  return s.omega_I + b_g;
}

/// The forward speed of the wheel origin at the state's time (eq. 12 with the gyro `gyro`).
double forward_speed(const State& x, const Eigen::Vector3d& gyro) {
  WheelMeas m;
  m.gyro = gyro;
  return predicted_wheel_velocity(x, m, nullptr).x();
}

}  // namespace

Eigen::Matrix<double, 1, 9> forward_increment_sensitivity(const State& x, double dt) {
  // R <- R Exp(dtheta): the body gravity R^T g moves by [g_b]x dtheta; b_a and g_G enter the specific force directly.
  const Eigen::RowVector3d fwd = x.R_I_W.col(0).transpose();
  const Eigen::Vector3d g_b = x.R_G_I.transpose() * x.g_G;
  Eigen::Matrix<double, 1, 9> a;
  a << dt * fwd * so3::hat(g_b), -dt * fwd, dt * fwd * x.R_G_I.transpose();
  return a;
}

WheelUpdater::WheelUpdater(const WheelConfig& config, bool estimate_extrinsic, double accel_noise)
    : cfg_(config), estimate_extrinsic_(estimate_extrinsic), scale_(config), slip_(config, accel_noise) {}

bool WheelUpdater::add(const WheelSample& s, double last_epoch) {
  return s.v_W.allFinite() && std::isfinite(s.t) && s.t > last_epoch - cfg_.max_age && buffer_.insert(s);
}

bool WheelUpdater::fuses(Mode mode) const {
  return cfg_.enabled && (mode == Mode::kLIW || cfg_.fuse_in == WheelFusion::kAlways);
}

int WheelUpdater::collect(double t_prev, double t_k, const ImuTrajectory& traj, const State& x_prior,
                          const StateMat& P_prior, Mode mode, std::vector<MeasurementModel*>& models) {
  model_.reset();
  delayed_model_.reset();
  epoch_.clear();
  epoch_t_.clear();
  verdict_ = WheelSlipVerdict{};
  scale_drift_var_ = 0.0;
  nhc_nis_ = std::numeric_limits<double>::quiet_NaN();
  if (!cfg_.enabled) return 0;
  const auto [b, e] = buffer_.window(t_prev - cfg_.max_age, t_k);  // late samples up to max_age
  WheelEpochStats stats;
  for (auto it = b; it != e; ++it) {
    WheelMeas m;
    m.v_W = Eigen::Vector3d(it->v_W.x(), 0.0, 0.0);  // NHC: the lateral and vertical velocity are zero
    m.gyro = gyro_at(traj, it->t, x_prior.b_g);
    Eigen::Vector3d dp;
    traj.relative(t_k, it->t, m.dR, dp, m.dv);
    epoch_.push_back(m);
    epoch_t_.push_back(it->t);
    stats.add(it->v_W.x());
  }
  if (!epoch_.empty()) nhc_nis_ = nhc_monitor(x_prior, P_prior);
  // The slip detector: the forward-speed change of the IMU propagation alone over the epoch.
  double imu_dv = 0.0, speed_prior = std::numeric_limits<double>::quiet_NaN();
  if (slip_.active()) {
    gyro_k_ = traj.empty() ? x_prior.b_g : gyro_at(traj, t_k, x_prior.b_g);
    speed_prior = forward_speed(x_prior, gyro_k_);
    if (has_post_) imu_dv = speed_prior - v_post_prev_;
  }
  const bool shares = detects_at_once();
  if (shares) slip_.note_sensitivity(forward_increment_sensitivity(x_prior, std::max(t_k - t_prev, 0.0)));
  // The detector watches in LIW only, where the wheel alone carries the along-roadway motion (in LIO the LiDAR sees
  // a change of the wheel's scale and teaches the scale again; without the wheel's aiding the IMU's tilt wanders,
  // and false changes were found there at a final stop and on leaving the UWB zone).
  const bool watch = mode == Mode::kLIW;  // (fused there whenever the wheel is enabled)
  verdict_ = slip_.observe(t_k, stats, imu_dv, scale_in_use(), scale_variance_in_use(), watch, fuses(mode), speed_prior);
  if (verdict_.change != 0.0) add_change(verdict_.change);
  // Fused at once, this epoch's samples are the steady ones that ended the slip: they use the scale they gave (with
  // the old one, one epoch of a +30 % zone's end tilted the state by 5 mrad on long_tunnel).
  scale_applied_ = shares && verdict_.scale && cfg_.estimate_scale;
  if (scale_applied_) {
    scale_.reset(*verdict_.scale, verdict_.scale_var);
    restart_stretch();
  }
  undo_.setZero();
  if (verdict_.take_back) {
    // The onset of a slip found without forward_delay: the samples since the detector's older window were fused at
    // once; their share of the corrections (and the position their velocity share moved since) is taken back.
    for (const Share& sh : shares_) {
      if (sh.t <= slip_.share_anchor() + 1e-9) continue;
      undo_ -= sh.dx;
      undo_.segment<3>(idx::kPos) -= sh.dx.segment<3>(idx::kVel) * (t_k - sh.t);
    }
    shares_.clear();
  }
  prior_ = x_prior;
  t_k_ = t_k;
  const bool delayed = cfg_.forward_delay > 0.0;
  const bool forward_ok = verdict_.health == WheelHealth::kOk && !delayed;
  if (delayed) collect_delayed(t_prev, t_k, traj, x_prior, mode, models);
  if (!fuses(mode) || epoch_.empty()) return 0;
  const double s = scale_in_use(), var_s = scale_variance_in_use();
  if (forward_ok || delayed_model_) {
    const double dd = std::abs(stats.sum / stats.n) / s * std::max(t_k - t_prev, 0.0);
    scale_drift_var_ = var_s * ((scale_distance_ + dd) * (scale_distance_ + dd) - scale_distance_ * scale_distance_);
    // slip_watch: the wheel believed through the changes found, the position along its axis is off by E(D)
    // (predicted_change_error); the covariance grows as E^2 does.
    const double e0 = predicted_change_error(scale_distance_), e1 = predicted_change_error(scale_distance_ + dd);
    scale_drift_var_ += std::max(0.0, e1 * e1 - e0 * e0);
    scale_distance_ += dd;
  }
  std::vector<WheelMeas> meas = epoch_;
  for (WheelMeas& m : meas) {
    m.v_W.x() /= s;
    m.extra_var = Eigen::Vector3d(m.v_W.x() * m.v_W.x() * var_s / (s * s), 0.0, 0.0);
    m.use_forward = forward_ok;  // a slipping or stuck wheel keeps its NHC rows only (so does a delayed one)
  }
  if (forward_ok) model_meas_ = meas;
  else model_meas_.clear();
  model_ = std::make_unique<WheelModel>(cfg_, estimate_extrinsic_, std::move(meas));
  models.push_back(model_.get());
  return static_cast<int>(epoch_.size());
}

void WheelUpdater::add_change(double change) {
  // Each change multiplies the wheel's reading over the truth (1 before the first). f is kept within [0.5, 2]: a
  // stuck wheel (f = 0) fuses no distance, and its error grows with the true one, which this does not see.
  change_error_ = predicted_change_error(scale_distance_);
  change_distance_ = scale_distance_;
  change_factor_ = std::clamp(change_factor_ * (1.0 + change), 0.5, 2.0);
}

void WheelUpdater::position_fixed() {
  change_error_ = 0.0;
  change_distance_ = scale_distance_;
}

void WheelUpdater::restart_stretch() {
  scale_distance_ = 0.0;
  change_factor_ = 1.0;
  change_error_ = 0.0;
  change_distance_ = 0.0;
}

void WheelUpdater::add_scale_drift(FilterState& b) const {
  if (!(scale_drift_var_ > 0.0)) return;
  const Eigen::Vector3d u = b.x.R_G_I * b.x.R_I_W.col(0);  // the wheel's forward axis in G
  add_common_position_noise(b.P, scale_drift_var_ * u * u.transpose());
}

double WheelUpdater::nhc_monitor(const State& x, const StateMat& P) const {
  // The prior's covariance over the columns the NHC rows see (rotation, velocity, gyro bias; eq. 13's Jacobian).
  constexpr int kCols[3] = {idx::kRot, idx::kVel, idx::kBg};
  Eigen::Matrix<double, 9, 9> P9;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) P9.block<3, 3>(3 * a, 3 * b) = P.block<3, 3>(kCols[a], kCols[b]);
  const Eigen::Vector2d var_nhc = cfg_.noise_std.tail<2>().cwiseProduct(cfg_.noise_std.tail<2>());
  double sum = 0.0;
  for (const WheelMeas& m : epoch_) {
    Eigen::Matrix<double, 3, 15> H;
    const Eigen::Vector3d v = predicted_wheel_velocity(x, m, &H);
    const Eigen::Matrix<double, 2, 9> H2 = H.block<2, 9>(1, 0);
    Eigen::Matrix2d S = H2 * P9 * H2.transpose();
    S.diagonal() += var_nhc;
    const Eigen::Vector2d r = m.v_W.tail<2>() - v.tail<2>();  // the NHC: lateral and vertical speed 0
    sum += r.dot(S.ldlt().solve(r));
  }
  return sum / static_cast<double>(epoch_.size());
}

void WheelUpdater::collect_delayed(double t_prev, double t_k, const ImuTrajectory& traj, const State& x_prior,
                                   Mode mode, std::vector<MeasurementModel*>& models) {
  if (!fuses(mode) || traj.empty()) {
    pending_.clear();
    return;
  }
  // The waiting samples' preintegration, extended by this epoch (wheel_delayed_model.hpp); this epoch's samples
  // start theirs at their own time.
  Eigen::Matrix3d dR_e;
  Eigen::Vector3d dp, dv_e;
  traj.relative(t_k, t_prev, dR_e, dp, dv_e);  // dv_e = v(t_prev) - v(t_k)
  for (PendingSpeed& q : pending_) q.m.extend(dR_e, -dv_e, x_prior.R_G_I, x_prior.g_G, t_k - t_prev);
  // A sample that no test of the detector will see before it would come due gains nothing by waiting: until
  // testing starts (slip_detect's warm-up, forward_delay + slip_settle after entering LIW) the delay grows from 0
  // to forward_delay over 2 forward_delay, so that the forward speed never pauses (the due times advance at 1.5x
  // the samples' during the ramp).
  const double L = cfg_.forward_delay;
  const double t_test = cfg_.slip_detect ? slip_.first_test() : -1e300;
  for (size_t i = 0; i < epoch_.size(); ++i) {
    PendingSpeed q;
    q.t = epoch_t_[i];
    q.due = std::max(q.t + L * std::clamp(1.0 - (t_test - L - q.t) / (2.0 * L), 0.0, 1.0), last_due_);
    last_due_ = q.due;
    q.m.speed = epoch_[i].v_W.x();
    q.m.gyro = epoch_[i].gyro;
    q.m.b_a_lin = x_prior.b_a;
    q.m.extend(epoch_[i].dR, -epoch_[i].dv, x_prior.R_G_I, x_prior.g_G, t_k - q.t);
    pending_.push_back(q);
  }
  // A slip (or slip_watch's stuck wheel) found now began after the detector's reference epoch: its samples never
  // reach the state; when it ends, only the samples of the steady span that ended it do.
  if (verdict_.event && !verdict_.reports_change()) {  // (a wheel_change drops nothing)
    const bool onset = verdict_.health != WheelHealth::kOk;
    const double t_cut = onset ? slip_.reference_time() : slip_.valid_from();
    pending_.erase(std::remove_if(pending_.begin(), pending_.end(),
                                  [&](const PendingSpeed& q) { return onset ? q.t > t_cut : q.t < t_cut; }),
                   pending_.end());
  }
  const double s = scale_in_use(), var_s = scale_variance_in_use();
  std::vector<WheelDelayedMeas> due;
  while (!pending_.empty() && pending_.front().due <= t_k + 1e-9) {
    if (verdict_.health == WheelHealth::kOk) {  // what came due during a slip is dropped
      WheelDelayedMeas m = pending_.front().m;
      m.speed /= s;
      m.extra_var = m.speed * m.speed * var_s / (s * s);
      due.push_back(m);
    }
    pending_.pop_front();
  }
  if (due.empty()) return;
  delayed_model_ = std::make_unique<WheelDelayedModel>(cfg_, std::move(due));
  models.push_back(delayed_model_.get());
}

void WheelUpdater::undo_slip_share(FilterState& b) const {
  if (undo_.isZero()) return;
  b.x = b.x.boxplus(undo_);
}

void WheelUpdater::note_share(const StateMat& P, bool valid) {
  if (!detects_at_once()) return;
  while (!shares_.empty() && shares_.front().t < t_k_ - (cfg_.slip_window + 2.0)) shares_.pop_front();
  Eigen::Matrix<double, 9, 1> w = Eigen::Matrix<double, 9, 1>::Zero();
  if (valid && model_ && verdict_.health == WheelHealth::kOk) {
    // The forward rows' share of the update: P+ H^T W r at the prior (the shares of all rows sum to the step).
    StateVec g = StateVec::Zero();
    const int nc = estimate_extrinsic_ ? 5 : 3;
    constexpr int kCols[5] = {idx::kRot, idx::kVel, idx::kBg, idx::kRotIW, idx::kPosIW};
    for (const WheelMeas& m : model_meas_) {
      Eigen::Matrix<double, 3, 15> H;
      const double r = m.v_W.x() - predicted_wheel_velocity(prior_, m, &H).x();
      const double var = cfg_.noise_std.x() * cfg_.noise_std.x() + m.extra_var.x();
      for (int c = 0; c < nc; ++c) g.segment<3>(kCols[c]) += H.block<1, 3>(0, 3 * c).transpose() * (r / var);
    }
    Share sh;
    sh.t = t_k_;
    sh.dx = P * g;
    shares_.push_back(sh);
    w << sh.dx.segment<3>(idx::kRot), sh.dx.segment<3>(idx::kBa), sh.dx.segment<3>(idx::kGrav);
  }
  slip_.note_wheel_share(w);
}

void WheelUpdater::learn_scale(double dt, const State& x, const StateMat& P, Mode mode, bool valid) {
  if (!cfg_.enabled) return;
  if (slip_.active()) {
    v_post_prev_ = forward_speed(x, gyro_k_);
    has_post_ = true;
  }
  if (!cfg_.estimate_scale) return;
  const Eigen::Matrix3d Pv = P.block<3, 3>(idx::kVel, idx::kVel);
  scale_.predict(dt);
  if (verdict_.scale && !scale_applied_) {
    scale_.reset(*verdict_.scale, verdict_.scale_var);
    restart_stretch();
  }
  if (mode == Mode::kLIW || !valid || verdict_.health != WheelHealth::kOk) return;
  // The filter's velocity error is correlated over about kScaleCorrelationTime (a LiDAR that slides along a weak
  // axis does so for seconds): the samples of that span count as one, or a slide would teach the scale at once.
  constexpr double kScaleCorrelationTime = 1.0;  // [s]
  const double inflation =
      epoch_.empty() ? 1.0 : std::max(1.0, kScaleCorrelationTime * static_cast<double>(epoch_.size()) / std::max(dt, 1e-3));
  const int taught_before = scale_.updates();
  for (const WheelMeas& m : epoch_) {
    Eigen::Matrix<double, 3, 15> H;
    const Eigen::Vector3d v_pred = predicted_wheel_velocity(x, m, &H);
    const double var_v = (H.block<1, 3>(0, 3) * Pv * H.block<1, 3>(0, 3).transpose())(0, 0);
    scale_.update(m.v_W.x(), v_pred.x(), var_v, inflation);
  }
  if (scale_.updates() > taught_before) restart_stretch();  // only a sample the estimator took restarts D
}

}  // namespace liuw
