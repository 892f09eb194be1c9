#include "liuw/core/wheel_slip.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace liuw {
namespace {

constexpr double kAverage = 0.5;        // [s] the wheel's speed is the mean of this span's samples
constexpr double kSpreadTime = 20.0;    // [s] time constant of the learnt spread of D
// [s] of watched drive before the first test of a run: the wheel's aiding teaches the IMU's tilt and bias first
// (a short drive that started in LIW found a "slip" 8 s in, with the IMU 0.045 m/s off over the window).
constexpr double kWarmup = 20.0;
constexpr double kEpsilon = 1e-9;
// While a re-learnt scale is in use, a change back towards the scale before the slip is found beyond this many
// sigmas (instead of slip_threshold): the end of a patch is expected.
constexpr double kBackSigmas = 4.0;

template <class... Args>
std::string format(const char* fmt, Args... args) {
  char buf[320];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

}  // namespace

const char* to_string(WheelHealth h) {
  switch (h) {
    case WheelHealth::kOk: return "ok";
    case WheelHealth::kSlip: return "slip";
    case WheelHealth::kStuck: return "stuck";
  }
  return "ok";
}

WheelSlipDetector::WheelSlipDetector(const WheelConfig& config, double accel_noise)
    : cfg_(config),
      // D of a clean drive: two means of ~25 samples with the configured wheel noise, and the configured
      // accelerometer noise integrated over the window; learnt down (or up) from there.
      var_d_(config.noise_std.x() * config.noise_std.x() * (2.0 / 25.0) +
             accel_noise * accel_noise * config.slip_window),
      var_d_start_(var_d_),
      var_wheel_(config.noise_std.x() * config.noise_std.x()) {
  shares_ = config.slip_detect && !(config.forward_delay > 0.0);
}

std::vector<double> WheelSlipDetector::clean_tracks(double anchor) const {
  std::vector<double> out(hist_.size());
  Eigen::Matrix<double, 9, 1> acc = Eigen::Matrix<double, 9, 1>::Zero();
  double corr = 0.0;
  for (size_t i = 0; i < hist_.size(); ++i) {
    const Epoch& e = hist_[i];
    if (e.t > anchor + kEpsilon) corr += e.a * acc;  // this epoch's increment, moved by the shares before it
    out[i] = e.track - corr;
    if (e.t > anchor + kEpsilon) acc += e.w;
  }
  return out;
}

double WheelSlipDetector::first_test() const {
  const double t_last = hist_.empty() ? valid_from_ : hist_.back().t;
  return std::max(valid_from_ + cfg_.slip_window + kAverage, t_last + std::max(0.0, kWarmup - watched_));
}

double WheelSlipDetector::sigma_d() const { return std::sqrt(var_d_); }
double WheelSlipDetector::wheel_noise() const { return std::sqrt(var_wheel_); }

bool WheelSlipDetector::window(double t0, double t1, double& speed, double& track, int& n,
                               const std::vector<double>* tracks) const {
  double sum = 0.0, sum_track = 0.0;
  n = 0;
  for (size_t i = 0; i < hist_.size(); ++i) {
    const Epoch& e = hist_[i];
    if (e.t <= t0 + kEpsilon || e.t > t1 + kEpsilon || e.wheel.n == 0) continue;
    n += e.wheel.n;
    sum += e.wheel.sum;
    sum_track += e.wheel.n * (tracks ? (*tracks)[i] : e.track);
  }
  if (n == 0) return false;
  speed = sum / n;
  track = sum_track / n;
  return true;
}

double WheelSlipDetector::threshold(double speed) const {
  return std::max(cfg_.slip_threshold * std::sqrt(var_d_), cfg_.slip_min_change * std::abs(speed));
}

void WheelSlipDetector::learn_spread(double d) {
  const double dt = hist_.size() >= 2 ? hist_.back().t - hist_[hist_.size() - 2].t : 0.0;
  const double a = std::clamp(dt / kSpreadTime, 0.0, 1.0);
  // A value beyond 3 sigma counts as 3 sigma, and the spread never exceeds its configured start: a change that
  // builds up slowly cannot inflate it without bound.
  var_d_ = std::min(var_d_ + a * (std::min(d * d, 9.0 * var_d_) - var_d_), var_d_start_);
}

WheelSlipVerdict WheelSlipDetector::observe(double t, const WheelEpochStats& wheel, double imu_dv, double scale,
                                            double scale_var, bool watch, bool fused, double speed) {
  WheelSlipVerdict v;
  if (!active() || !(scale > 0.0)) return v;
  if ((watch || fused) && !hist_.empty()) watched_ += std::clamp(t - hist_.back().t, 0.0, 1.0);
  Epoch e;
  e.t = t;
  e.wheel = wheel;
  e.track = (hist_.empty() ? 0.0 : hist_.back().track) + (std::isfinite(imu_dv) ? imu_dv : 0.0);
  e.a = pending_a_;
  pending_a_.setZero();
  hist_.push_back(e);
  const double keep = std::max(cfg_.slip_window, cfg_.slip_settle) + kAverage + 1.0;
  while (!hist_.empty() && hist_.front().t < t - keep) hist_.pop_front();
  if (wheel.n >= 2) {  // the wheel's noise from the spread of the epoch's samples (the speed barely changes in it)
    const double var = (wheel.sum_sq - wheel.sum * wheel.sum / wheel.n) / (wheel.n - 1);
    if (std::abs(wheel.sum / wheel.n) > cfg_.stuck_speed && var >= 0.0) var_wheel_ += 0.02 * (var - var_wheel_);
  }
  if (!watch) {  // the wheel's forward speed is not fused: LiDAR / UWB hold the speed, the scale's gate the scale
    // Testing starts once the wheel has aided the IMU for a while (its speed fused for slip_settle seconds, after
    // wheel.forward_delay when it is fused late): on entering LIW the tilt that LiDAR alone held is off by a
    // milliradian or two, and the IMU's speed change over the first window would look like a slip.
    valid_from_ = t + cfg_.forward_delay + cfg_.slip_settle;
    if (health_ != WheelHealth::kOk) {
      v.event = "wheel_ok";
      v.message = held_stuck_
                      ? format("wheel: the hold of the stuck wheel ends after %.1f s: LiDAR / UWB constrain the motion",
                               t - t_onset_)
                      : format("wheel: the slip ends after %.1f s: LiDAR / UWB constrain the motion (the scale %.4f is "
                               "learnt from them)",
                               t - t_onset_, relearnt_ ? baseline_ : scale);
      if (relearnt_) {
        v.scale = baseline_;
        v.scale_var = baseline_var_;
        relearnt_ = false;
      }
      health_ = WheelHealth::kOk;
      held_stuck_ = false;
    }
    peak_.reset();
  } else if (held_stuck_) {
    check_unstuck(t, scale, speed, v);
  } else if (health_ == WheelHealth::kOk && check_stuck(t, scale, speed, v)) {
    // (a zero reading while the prior moves: held before it is fused, also in the warm-up and after a slip)
  } else if (!cfg_.slip_detect) {
    check_change(t, scale, v);
  } else if (health_ == WheelHealth::kOk) {
    check_onset(t, scale, scale_var, v);
  } else {
    check_recovery(t, scale, v);
  }
  v.health = health_;
  return v;
}

std::optional<WheelSlipDetector::Change> WheelSlipDetector::change_over_window(double t, double scale) const {
  const double t_b = t - cfg_.slip_window;
  if (watched_ < kWarmup) return std::nullopt;
  if (t_b - kAverage < valid_from_ || hist_.front().t > t_b - kAverage + kEpsilon) return std::nullopt;  // not enough clean history
  double u_a, track_a, u_b, track_b;
  int n_a, n_b;
  const std::vector<double> clean = shares_ ? clean_tracks(t_b - kAverage) : std::vector<double>();
  const std::vector<double>* tracks = shares_ ? &clean : nullptr;
  if (!window(t - kAverage, t, u_a, track_a, n_a, tracks) || !window(t_b - kAverage, t_b, u_b, track_b, n_b, tracks))
    return std::nullopt;
  Change c;
  c.v_b = u_b / scale;
  c.track_b = track_b;
  // (with the wheel's share taken out, the track's last value differs from the raw one by what onset shifts)
  c.track_shift = shares_ ? hist_.back().track - clean.back() : 0.0;
  const double imu_change = track_a - track_b;
  c.speed_now = c.v_b + imu_change;
  c.speed_last = c.v_b + hist_.back().track - c.track_shift - track_b;
  c.d = (u_a - u_b) / scale - imu_change;
  c.speed_max = std::max(std::abs(c.v_b), std::abs(c.speed_now));
  c.u_a = u_a;
  c.n_b = n_b;
  if (c.speed_max < cfg_.min_speed_for_scale) return std::nullopt;
  return c;
}

void WheelSlipDetector::check_change(double t, double scale, WheelSlipVerdict& v) {
  const std::optional<Change> c = change_over_window(t, scale);
  // A change that ends near rest is a stop (the wheel's reading and the IMU's settle at different moments), not a
  // change of the scale: the IMU's speed must stay above min_speed_for_scale, over the window and at its last epoch
  // (a hard stop's window still averages the speed before it).
  const bool beyond = c && std::abs(c->d) > threshold(c->speed_max) &&
                      std::min(std::abs(c->speed_now), std::abs(c->speed_last)) >= cfg_.min_speed_for_scale;
  if (c && std::abs(c->d) <= threshold(c->speed_max) && !peak_) learn_spread(c->d);  // as check_onset learns
  if (beyond && (!peak_ || std::abs(c->d) > std::abs(peak_->d))) {
    peak_ = c;  // still growing
    return;
  }
  if (!peak_) return;
  // A change that ends in a zero reading, or with the vehicle (nearly) standing, is a stop (check_stuck takes a zero
  // while moving), no change of the scale.
  if (std::abs(peak_->u_a / scale) < cfg_.stuck_speed || (c && std::abs(c->speed_last) < cfg_.min_speed_for_scale)) {
    peak_.reset();
    return;
  }
  v.event = "wheel_change";
  // The wheel read (1 + change) times the truth since the change, relative to the IMU-carried speed, which starts
  // from the wheel's reading before it: new over old reading, at most a doubling.
  v.change = std::clamp(peak_->d / peak_->speed_now, -0.5, 1.0);
  v.message = format("wheel: its speed changed by %+.3f m/s against the IMU's over the window (%.1f sigma, scale "
                     "%+.1f %%): still fused, the covariance along its axis grows by the error this predicts",
                     peak_->d, std::abs(peak_->d) / std::sqrt(var_d_), 100.0 * v.change);
  peak_.reset();
  valid_from_ = t + cfg_.slip_window;  // the next test sees only windows after this change
}

std::optional<double> WheelSlipDetector::last_reading(double scale) const {
  const Epoch& last = hist_.back();
  if (last.wheel.n == 0) return std::nullopt;
  return last.wheel.sum / last.wheel.n / scale;
}

bool WheelSlipDetector::check_stuck(double t, double scale, double speed, WheelSlipVerdict& v) {
  // A wheel that reads zero while the filter's prior (the IMU propagation) says the vehicle moves is stuck, not
  // scaled: found in the epoch whose samples read zero, before they are fused, without the window (so also in the
  // warm-up and after a change); at a stop the prior's speed is near zero too.
  const std::optional<double> reading = last_reading(scale);
  if (!reading || !(std::abs(*reading) < cfg_.stuck_speed) || !(std::abs(speed) >= cfg_.min_speed_for_scale))
    return false;
  health_ = WheelHealth::kStuck;
  held_stuck_ = true;
  t_onset_ = t;
  t_ref_ = hist_.size() >= 2 ? hist_[hist_.size() - 2].t : t;  // the zeros began after the previous epoch
  peak_.reset();  // (a change still growing is not counted)
  v.event = "wheel_stuck";
  v.message = format("wheel: stuck (reads %.3f m/s while the IMU says %.3f): its forward speed is not fused until it "
                     "turns again",
                     *reading, speed);
  return true;
}

void WheelSlipDetector::check_unstuck(double t, double scale, double speed, WheelSlipVerdict& v) {
  const double lasted = t - t_onset_;
  const std::optional<double> reading = last_reading(scale);
  // Turning again: the epoch's mean reading is at least half the IMU-carried speed (an epoch whose samples are
  // mostly still zero waits for the next).
  const bool turning = reading && std::abs(*reading) >= std::max(cfg_.stuck_speed, 0.5 * std::abs(speed));
  // The zero is right: the prior stands, with hysteresis against the stuck test's min_speed_for_scale (a wheel stuck
  // at about that speed would flap otherwise).
  const bool stands = std::abs(speed) < 0.5 * cfg_.min_speed_for_scale;
  if (!turning && !stands && lasted <= cfg_.slip_max_time) return;
  v.event = "wheel_ok";
  v.message = turning  ? format("wheel: turns again after %.1f s; its forward speed is fused again", lasted)
              : stands ? format("wheel: the IMU says the vehicle stands %.1f s after the wheel stuck; its forward "
                                "speed is fused again",
                                lasted)
                       : format("wheel: still reads zero %.1f s after it stuck (wheel.slip_max_time); its forward "
                                "speed is fused again",
                                lasted);
  health_ = WheelHealth::kOk;
  held_stuck_ = false;
  // As on entering LIW: the IMU carried the speed alone during the hold, and the wheel needs slip_settle to pull it
  // back before a window may start (an echo of +100 % was found 3 s after the release otherwise).
  valid_from_ = t + cfg_.forward_delay + cfg_.slip_settle;
}

void WheelSlipDetector::check_onset(double t, double scale, double scale_var, WheelSlipVerdict& v) {
  const std::optional<Change> c = change_over_window(t, scale);
  if (!c) return;
  const double t_b = t - cfg_.slip_window;
  // The floor on the larger speed of the window: a scale that is a few per cent off turns a braking from 1.2 m/s
  // into a D of that fraction of the whole change, which is no slip.
  // While a re-learnt scale is in use (inside a slip patch) its end is expected: a change back towards the scale
  // before the patch needs kBackSigmas (the end of slip_tunnel's +12 % patch, a ramp longer than the window, stayed
  // below 5 sigma on seed 105 and the patch's scale was kept for the rest of the drive; found at 4.1-4.7 sigma on
  // seeds 18 and 101-105). At 3 sigma a noisy IMU found false ends inside a patch (WheelSlip.TheEndOfAPatch...).
  const bool back = relearnt_ && c->d * (baseline_ / scale - 1.0) > 0.0;
  const double limit = back ? std::max(kBackSigmas * std::sqrt(var_d_), cfg_.slip_min_change * std::abs(c->speed_max))
                            : threshold(c->speed_max);
  if (std::abs(c->d) <= limit) {
    learn_spread(c->d);
    return;
  }
  // A change that ends near rest is a stop (the wheel's reading and the IMU's settle at different moments), as in
  // check_change: the reentry scenario's final stop raised a "slip" at 0.03 m/s.
  if (std::min(std::abs(c->speed_now), std::abs(c->speed_last)) < cfg_.min_speed_for_scale) return;
  // The anchor of the IMU-carried speed: the last epoch of the older window, before the change.
  const Epoch* ref = &hist_.front();
  for (const Epoch& e : hist_) {
    if (e.t <= t_b + kEpsilon) ref = &e;
  }
  t_onset_ = t;
  // The IMU-carried speed starts from the wheel's own speed before the change (the older window's mean with the
  // scale then; the posterior there may itself be IMU-carried when the wheel is fused late).
  t_ref_ = ref->t;
  // Without forward_delay the IMU's track since the older window carries the wheel's share (undone in the state by
  // WheelUpdater at this onset): the IMU-carried speed continues from the clean track.
  track_ref_ = c->track_b + c->track_shift;
  share_anchor_ = t_b - kAverage;
  v_ref_ = c->v_b;
  var_anchor_ = var_wheel_ / c->n_b;
  var_ref_ = var_anchor_ + c->v_b * c->v_b * scale_var / (scale * scale);
  scale_before_ = scale;
  if (!relearnt_) {  // the scale LiDAR / UWB taught (or the prior): a slip that ends returns to it
    baseline_ = scale;
    baseline_var_ = scale_var;
  }
  const std::optional<double> reading = last_reading(scale);
  const bool stuck = reading && std::abs(*reading) < cfg_.stuck_speed && std::abs(c->speed_now) > cfg_.min_speed_for_scale;
  health_ = stuck ? WheelHealth::kStuck : WheelHealth::kSlip;
  v.take_back = shares_;
  v.event = stuck ? "wheel_stuck" : "wheel_slip";
  v.message = format(stuck ? "wheel: stuck (reads %.3f m/s while the IMU says %.3f; its speed changed by %+.3f m/s "
                             "against the IMU over the window, %.1f sigma): its forward speed is not fused until it agrees again"
                           : "wheel: slip (reads %.3f m/s where the IMU says %.3f; its speed changed by %+.3f m/s "
                             "against the IMU over the window, %.1f sigma): its forward speed is not fused until it agrees again",
                     c->u_a / scale, c->speed_now, c->d, std::abs(c->d) / std::sqrt(var_d_));
}

void WheelSlipDetector::check_recovery(double t, double scale, WheelSlipVerdict& v) {
  const double lasted = t - t_onset_;
  if (lasted > cfg_.slip_max_time) {  // the IMU alone cannot carry the speed for long: back to the wheel
    v.event = "wheel_ok";
    v.message = format("wheel: no steady reading %.1f s after the slip (wheel.slip_max_time); its forward speed is "
                       "fused again with the scale %.4f",
                       lasted, scale);
    health_ = WheelHealth::kOk;
    valid_from_ = t;
    return;
  }
  const double t0 = t - cfg_.slip_settle;
  if (t0 < t_onset_ - kEpsilon) return;  // a settle span entirely after the onset
  const double t_half = t - 0.5 * cfg_.slip_settle;
  double u, track, u1, track1, u2, track2;
  int n, n1, n2;
  if (!window(t0, t, u, track, n) || !window(t0, t_half, u1, track1, n1) || !window(t_half, t, u2, track2, n2)) return;
  const double speed_imu = v_ref_ + (track - track_ref_);  // the IMU-carried speed over the span
  const bool rest = std::abs(u / scale) < cfg_.stuck_speed && std::abs(speed_imu) < cfg_.min_speed_for_scale;
  // Steady: neither the wheel's speed nor its difference to the IMU's changed between the halves of the span (the
  // IMU's tilt, disturbed while the filter still fused the slipping wheel, must not make a ramp look steady).
  const double limit = threshold(speed_imu) / 3.0;
  const bool steady = std::abs((u2 - u1) / scale) < limit && std::abs((u2 - u1) / scale - (track2 - track1)) < limit;
  const bool turning = std::abs(u / scale) > cfg_.stuck_speed && std::abs(speed_imu) > cfg_.min_speed_for_scale;
  if (!rest && !(steady && turning)) return;
  v.event = "wheel_ok";
  if (rest) {
    v.message = format("wheel: agrees again after %.1f s (at rest); scale %.4f kept", lasted, scale);
  } else {
    // The ratio of the wheel's speed to the IMU-carried one; the latter's variance grows from the anchor's as
    // D's learnt spread does over its window.
    const double s_new = u / speed_imu;
    // The ratio's variance from the anchor's variance `var_start`, grown as D's learnt spread over its window.
    auto ratio_var = [&](double var_start) {
      const double var_speed = var_start + var_d_ * (t - t_ref_) / cfg_.slip_window;
      return (var_wheel_ / n + s_new * s_new * var_speed) / (speed_imu * speed_imu);
    };
    const double var_new = ratio_var(var_ref_);
    // s_new / scale without the scale's own uncertainty: the IMU-carried speed starts from the wheel's speed
    // divided by that scale, so both carry the same scale error (a run whose scale LiDAR / UWB never taught
    // would otherwise keep the old scale through a real slip, and fuse the slipping wheel).
    const double var_rel = ratio_var(var_anchor_) / (scale * scale);
    if (!(std::abs(s_new / scale - 1.0) <= cfg_.slip_max_change)) {
      v.message = format("wheel: agrees again after %.1f s; scale %.4f kept (the wheel's ratio to the IMU-carried "
                         "speed, %.4f, is more than wheel.slip_max_change from it)",
                         lasted, scale, s_new);
    } else if (relearnt_ && std::abs(s_new - baseline_) <= 3.0 * std::sqrt(var_new + baseline_var_)) {
      v.scale = baseline_;
      v.scale_var = baseline_var_;
      relearnt_ = false;
      v.message = format("wheel: agrees again after %.1f s; back to the scale before the slip, %.4f -> %.4f (the "
                         "wheel's ratio to the IMU-carried speed is %.4f)",
                         lasted, scale, baseline_, s_new);
    } else if (std::abs(s_new / scale - 1.0) <= 3.0 * std::sqrt(var_rel)) {
      v.message = format("wheel: agrees again after %.1f s; scale %.4f kept (the wheel's ratio to the IMU-carried "
                         "speed is %.4f, %.1f sigma from it)",
                         lasted, scale, s_new, std::abs(s_new / scale - 1.0) / std::sqrt(var_rel));
    } else {
      v.scale = s_new;
      v.scale_var = var_new;
      relearnt_ = true;
      v.message = format("wheel: agrees again after %.1f s; scale %.4f -> %.4f +- %.4f (the wheel's ratio to the "
                         "IMU-carried speed)",
                         lasted, scale_before_, s_new, std::sqrt(var_new));
    }
  }
  health_ = WheelHealth::kOk;
  valid_from_ = t0;
}

}  // namespace liuw
