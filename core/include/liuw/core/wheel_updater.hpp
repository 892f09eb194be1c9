// The wheel's part of an epoch (eq. 10-13): buffers the samples, and per epoch compensates those taken in the
// window to t_k once (rotation and velocity change from the IMU trajectory, the gyro at the sample's time). In LIW
// (or with wheel.fuse_in "always") they become the NHC velocity model, the forward speed divided by the learnt
// wheel scale; in LIU / LIO they teach the wheel-scale estimator after the update (beyond the paper). In every mode
// their NHC rows' innovation is monitored (nhc_nis). With wheel.slip_detect (the default) the slip detector
// (wheel_slip.hpp) compares in LIW the wheel's speed changes with the IMU's, without the wheel's own share of the
// corrections (note_share): while it finds a slip or a stuck wheel the forward row is not fused and the scale not
// taught, at a slip's onset the share of the samples fused since the detector's older window is taken back
// (undo_slip_share), and afterwards the scale is re-learnt. Without it (wheel.slip_watch) the same test runs in
// LIW, the wheel stays fused, and the changes it finds grow the covariance along the wheel's axis
// (add_scale_drift). With
// wheel.forward_delay > 0 the forward rows are fused that much later (wheel_delayed_model.hpp), once the detector
// has seen the seconds after them (until the detector's testing starts the delay ramps up from 0, so that the
// forward speed never pauses); the NHC rows stay at once.
#pragma once

#include <deque>
#include <memory>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/deskew.hpp"
#include "liuw/core/filter_state.hpp"
#include "liuw/core/ieskf.hpp"
#include "liuw/core/mode.hpp"
#include "liuw/core/timed_buffer.hpp"
#include "liuw/core/wheel_delayed_model.hpp"
#include "liuw/core/wheel_model.hpp"
#include "liuw/core/wheel_scale.hpp"
#include "liuw/core/wheel_slip.hpp"

namespace liuw {

/// How an epoch's IMU forward-speed change (the prior's forward speed minus the last posterior's, over dt) moves with
/// the estimate's [dtheta (body), b_a, g_G] before it: the slip detector's take-out of the wheel's share.
Eigen::Matrix<double, 1, 9> forward_increment_sensitivity(const State& x, double dt);

class WheelUpdater {
 public:
  /// `config` must outlive the updater; `accel_noise` is imu.accel_noise (the slip detector's starting spread).
  WheelUpdater(const WheelConfig& config, bool estimate_extrinsic, double accel_noise);
  /// Buffers a sample; false (dropped) when it is not finite, a duplicate, or taken more than wheel.max_age before
  /// the last processed epoch (a late sample within max_age joins the next epoch).
  bool add(const WheelSample& sample, double last_epoch);
  /// Compensates the samples of (t_prev - max_age, t_k] to t_k with the epoch's IMU trajectory and the prior's gyro bias, monitors their NHC rows (nhc_nis), and
  /// appends the velocity model to `models` when `mode` fuses the wheel. Runs the slip detector on the samples
  /// against the IMU's speed change since the last posterior; its verdict is in slip(). Returns the number of
  /// samples fused.
  int collect(double t_prev, double t_k, const ImuTrajectory& traj, const State& x_prior, const StateMat& P_prior,
              Mode mode, std::vector<MeasurementModel*>& models);
  /// The forward speed fused this epoch was divided by a scale known to var_s only, and that error is one for the
  /// whole stretch since the scale was last taught, not one per sample: over the epoch's dd metres the position
  /// along the wheel's axis (and the map built from it) gains var_s ((D + dd)^2 - D^2), D the distance fused since
  /// (so var_s D^2 in all; nothing with wheel.estimate_scale off). With wheel.slip_watch, the changes of the
  /// scale found in the stretch (believed, not dropped) add what the error they predict grows by, E(D + dd)^2 -
  /// E(D)^2 when positive: E integrates 1 - 1 / f per metre fused, f the product of (1 + change) of the changes
  /// found before. Nothing when no forward row was fused.
  void add_scale_drift(FilterState& b) const;
  /// wheel.slip_detect without forward_delay: at a slip's onset, takes back the share of the corrections that the
  /// wheel's forward rows made since the detector's older window (they were the slip's), before the update.
  void undo_slip_share(FilterState& b) const;
  /// After the update (P_post; `valid`: the guard kept it): this epoch's forward rows' share of the correction, kept
  /// for undo_slip_share and given to the detector.
  void note_share(const StateMat& P_post, bool valid);
  /// The UWB fixed the position this epoch: the error the slip_watch's changes made so far is observed (and
  /// corrected with the covariance it had); from here on only their product keeps growing an error, from 0.
  void position_fixed();
  /// This epoch's NHC innovation monitor (every mode): the mean over its samples of the normalised innovation
  /// squared of the lateral and vertical rows against the prior (2 dof: about 2 when the covariance is honest and
  /// the wheel does not skid); NaN without samples.
  double nhc_nis() const { return nhc_nis_; }
  /// This epoch's verdict of the slip detector (event and log line on a change).
  const WheelSlipVerdict& slip() const { return verdict_; }
  /// After the update: the scale's random walk over the epoch, the posterior's forward speed (the start of the
  /// next epoch's IMU speed change for the slip detector), a scale re-learnt after a slip, and in LIU / LIO (a `valid` posterior, the wheel not slipping) one
  /// scale observation per collected sample against the posterior's forward velocity.
  void learn_scale(double dt, const State& x, const StateMat& P, Mode mode, bool valid);
  double scale() const { return scale_.scale(); }
  /// Drops the samples at or before t (consumed).
  void prune_through(double t) { buffer_.prune_through(t); }
  /// Drops samples older than t (a bounded buffer when the epochs stop); returns how many.
  size_t drop_before(double t) { return buffer_.prune_before(t); }

 private:
  bool fuses(Mode mode) const;
  /// wheel.slip_detect without forward_delay: the forward speed is fused at once and the wheel's share of each
  /// update is kept (the detector's IMU reference without it; taken back at a slip's onset).
  bool detects_at_once() const { return cfg_.slip_detect && !(cfg_.forward_delay > 0.0); }
  /// The mean NIS of epoch_'s NHC rows against the prior (x, P).
  double nhc_monitor(const State& x, const StateMat& P) const;
  /// The scale the forward speed is divided by (1 without wheel.estimate_scale), and its variance.
  double scale_in_use() const { return cfg_.estimate_scale ? scale_.scale() : 1.0; }
  double scale_variance_in_use() const { return cfg_.estimate_scale ? scale_.variance() : 0.0; }
  /// wheel.forward_delay > 0: this epoch's samples wait, those taken forward_delay ago are fused (unless a slip
  /// was found meanwhile) as WheelDelayedModel rows.
  void collect_delayed(double t_prev, double t_k, const ImuTrajectory& traj, const State& x_prior, Mode mode,
                       std::vector<MeasurementModel*>& models);
  const WheelConfig& cfg_;
  bool estimate_extrinsic_;
  TimedBuffer<WheelSample> buffer_;
  WheelScaleEstimator scale_;
  WheelSlipDetector slip_;
  WheelSlipVerdict verdict_;
  Eigen::Vector3d gyro_k_ = Eigen::Vector3d::Zero();  // raw gyro at t_k (the forward speed's lever-arm term)
  double v_post_prev_ = 0.0;                          // the last posterior's forward speed
  bool has_post_ = false;
  double nhc_nis_ = 0.0;
  double scale_distance_ = 0.0;    // D of add_scale_drift: forward distance fused since the scale was last taught
  double scale_drift_var_ = 0.0;   // this epoch's var_s ((D + dd)^2 - D^2) [m^2], and the changes' share
  // slip_watch: the changes of the wheel's scale found in this stretch, as the wheel's reading over the truth since
  // the last of them (f, the product of their 1 + change, kept within [0.5, 2]), and the error they predict at the
  // distance D where it was found (or where UWB last fixed the position).
  double change_factor_ = 1.0, change_error_ = 0.0, change_distance_ = 0.0;
  /// The position error along the wheel's axis that the changes of this stretch predict at D [m]: D metres fused
  /// with the reading f are D / f true ones, off by D (1 - 1 / f).
  double predicted_change_error(double D) const {
    return change_error_ + (1.0 - 1.0 / change_factor_) * (D - change_distance_);
  }
  /// A change found at the current D.
  void add_change(double change);
  /// The scale was taught: D and the changes start afresh.
  void restart_stretch();
  struct Share {
    double t = 0.0;
    StateVec dx = StateVec::Zero();
  };
  std::deque<Share> shares_;
  StateVec undo_ = StateVec::Zero();
  State prior_;
  bool scale_applied_ = false;  // this epoch's re-learnt scale was applied before its rows
  double t_k_ = 0.0;
  std::vector<WheelMeas> model_meas_;  // the rows of model_ when its forward rows are fused
  std::vector<WheelMeas> epoch_;    // this epoch's samples compensated to t_k, measured forward speed in v_W.x()
  std::unique_ptr<WheelModel> model_;
  std::vector<double> epoch_t_;  // the stamps of epoch_
  struct PendingSpeed {
    double t = 0.0;
    double due = 0.0;    // fused at the first epoch at or after this time
    WheelDelayedMeas m;  // raw speed; IMU motion back from the latest epoch
  };
  std::deque<PendingSpeed> pending_;
  double last_due_ = -1e300;  // due times stay in the order of the samples
  std::unique_ptr<WheelDelayedModel> delayed_model_;
};

}  // namespace liuw
