// Wheel slip and stuck-wheel detection (beyond the paper). In LIW the wheel is the only sensor along the roadway,
// and a wheel that slips on a wet floor reads more than the vehicle moves. A constant scale error is invisible to
// the IMU (WheelScaleEstimator learns it where LiDAR or UWB constrain the motion), but a change of the scale is
// not: the wheel's speed changes while the IMU feels no acceleration.
//
// In LIW, per epoch the detector compares the change of the wheel's forward speed over `wheel.slip_window` seconds
// (the mean of the samples of the last 0.5 s against the mean of the 0.5 s that ended slip_window earlier, divided
// by the scale) with the change of the forward speed that the IMU propagation gives over the same span (the prior
// of each epoch minus the posterior of the one before, summed). With the forward speed fused at once (the default,
// forward_delay 0) the wheel's corrections of the attitude, b_a and g since the older window would make the IMU's
// change follow the wheel's: WheelUpdater notes each epoch's sensitivity (note_sensitivity) and the wheel's share
// of each update (note_wheel_share), and the windows take that share out (clean_tracks). Their difference D is
// zero-mean while the scale holds. Its spread sigma_D is learnt online on the clean
// drive (starting from the configured wheel and accelerometer noise, so that a fresh start is conservative). A
// |D| above max(slip_threshold * sigma_D, slip_min_change * |v|) is a slip, or a stuck wheel when the wheel
// reads below `stuck_speed` while the IMU says the vehicle moves.
//
// While a slip lasts the wheel's forward row is not fused (its NHC rows stay) and the IMU carries the along-track
// speed from the wheel's own speed before the change. When the wheel has been steady for slip_settle
// seconds (the change of its speed between the two halves of that span agrees with the IMU's), the scale is
// re-learnt as the ratio of the wheel's speed to that IMU-carried speed, with the variance of both; a ratio within
// 3 sigma of the old scale (the sigma of the change alone: the IMU-carried speed starts from the wheel's speed
// divided by the old scale, so the scale's own uncertainty is common to both) keeps the old one (a stuck wheel
// that turns again), one within 3 sigma of the scale
// before the slip restores that one (the end of a slip patch), one further than slip_max_change
// is refused. A wheel that reads zero while the IMU says the vehicle stands is right whatever its scale: the slip
// ends there too; and after slip_max_time the wheel is fused again whatever it reads (the IMU's speed drifts).
// In LIU and LIO the detector tests nothing: without the wheel's aiding there the IMU's tilt, held by a
// weak LiDAR alone, wanders enough (±0.03 m/s over 3 s on slip_tunnel's plain LIO stretch) to look like slips,
// while the velocity that LiDAR or UWB pin down keeps the scale estimator's own 3-sigma gate honest. For the same
// reason testing starts only once the wheel has aided the IMU for slip_settle seconds after entering LIW (after
// forward_delay + slip_settle): on slip_tunnel with other seeds a test from the start of LIW found slips there;
// and in a run, only after 20 s of watched drive (the IMU's tilt and bias are learnt first).
//
// With slip_detect off and wheel.slip_watch on the same test runs in LIW and a change of the scale
// is not dropped: it is reported once at the peak of |D| (event wheel_change, `change` = the wheel's new reading
// over its old one, minus 1), the next test sees only windows that begin slip_window after it (the filter fused the
// change and tilted towards it: an echo of opposite sign followed), and a change whose IMU speed is below
// min_speed_for_scale is a stop. WheelUpdater turns the changes into covariance. With either key, a wheel that
// reads zero while the filter's prior (the IMU propagation) says the vehicle moves is stuck (event wheel_stuck, found in the epoch whose
// samples read zero, before they are fused, in LIW; no window needed): its forward speed is not fused until it turns
// again (or the prior says the vehicle stands, or slip_max_time), and the IMU carries the speed.
#pragma once

#include <Eigen/Core>
#include <cstring>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "liuw/core/config.hpp"

namespace liuw {

enum class WheelHealth { kOk, kSlip, kStuck };
const char* to_string(WheelHealth h);

/// The wheel samples of one epoch: their count, and the sum and sum of squares of their measured forward speeds
/// (raw, before the scale).
struct WheelEpochStats {
  int n = 0;
  double sum = 0.0, sum_sq = 0.0;
  void add(double speed) {
    ++n;
    sum += speed;
    sum_sq += speed * speed;
  }
};

struct WheelSlipVerdict {
  WheelHealth health = WheelHealth::kOk;  ///< kOk: this epoch's forward speed may be fused
  const char* event = nullptr;            ///< "wheel_slip", "wheel_stuck" or "wheel_ok" when the state changed
  std::string message;                    ///< the log line of a change
  std::optional<double> scale;            ///< a re-learnt scale (with "wheel_ok" after a slip)
  double scale_var = 0.0;                 ///< its variance
  /// wheel.slip_watch (slip_detect off): the relative change of the wheel's scale found this epoch (event
  /// "wheel_change"; the wheel stays kOk and fused), 0 otherwise.
  double change = 0.0;
  /// A slip (or stuck wheel) found by its window, after samples of it were fused at once: their share is to be
  /// taken back (WheelUpdater, wheel.slip_detect without forward_delay). A zero reading found before it is fused
  /// leaves this false.
  bool take_back = false;
  /// Whether this epoch reports slip_watch's change of the scale (event "wheel_change": nothing is dropped).
  bool reports_change() const { return event != nullptr && std::strcmp(event, "wheel_change") == 0; }
};

class WheelSlipDetector {
 public:
  /// `accel_noise`: imu.accel_noise, the start of the learnt spread.
  WheelSlipDetector(const WheelConfig& config, double accel_noise);
  /// One epoch at t: its wheel samples, the forward-speed change of the IMU propagation over the epoch, the scale
  /// in use with its variance, and whether the wheel's forward speed is fused in this epoch's mode (`watch`):
  /// elsewhere (LIU, LIO) nothing is tested, a slip ends, and the windows start afresh when it is fused again.
  /// `fused`: the forward speed is fused although not watched (slip_watch in LIO with fuse_in: always): the
  /// wheel's aiding counts towards the warm-up.
  /// `speed`: the forward speed of the filter's prior at t (slip_watch's stuck-wheel test; NaN: not known).
  WheelSlipVerdict observe(double t, const WheelEpochStats& wheel, double imu_dv, double scale, double scale_var,
                           bool watch = true, bool fused = false,
                           double speed = std::numeric_limits<double>::quiet_NaN());
  WheelHealth health() const { return health_; }
  /// Whether the detector runs: wheel.slip_detect, or wheel.slip_watch (it then reports changes and holds a stuck
  /// wheel).
  bool active() const { return cfg_.slip_detect || cfg_.slip_watch; }
  /// During a slip: the epoch whose posterior anchors the IMU-carried speed (the last before the change).
  double reference_time() const { return t_ref_; }
  /// Samples before this time belong to a slip (or to a span the detector could not test): not to be fused late.
  double valid_from() const { return valid_from_; }
  /// The earliest time the next onset test can run (the warm-up, a full window after valid_from); a past time
  /// when testing runs.
  double first_test() const;
  /// wheel.slip_detect without forward_delay: the next epoch's IMU speed change moves by `a` . dz when the
  /// estimate's [dtheta (body), b_a, g_G] moved by dz before it (note before observe)...
  void note_sensitivity(const Eigen::Matrix<double, 1, 9>& a) { pending_a_ = a; }
  /// ... and this epoch's forward wheel rows moved the estimate's [dtheta, b_a, g_G] by w (note after the update):
  /// the tests take the wheel's own share out of the IMU's speed change over their window.
  void note_wheel_share(const Eigen::Matrix<double, 9, 1>& w) {
    if (!hist_.empty()) hist_.back().w = w;
  }
  /// The start of the older window of the last onset: the wheel's corrections since then are the slip's.
  double share_anchor() const { return share_anchor_; }
  /// The learnt spread of D [m/s] and the wheel's per-sample noise [m/s].
  double sigma_d() const;
  double wheel_noise() const;

 private:
  struct Epoch {
    double t = 0.0;
    WheelEpochStats wheel;
    double track = 0.0;  ///< cumulative forward-speed change of the IMU propagation
    Eigen::Matrix<double, 1, 9> a = Eigen::Matrix<double, 1, 9>::Zero();  ///< note_sensitivity
    Eigen::Matrix<double, 9, 1> w = Eigen::Matrix<double, 9, 1>::Zero();  ///< note_wheel_share
  };
  /// Sample-weighted means over the epochs in (t0, t1]: the wheel's speed, and the IMU track (without the wheel's
  /// share since `anchor` when tracks are given, from clean_tracks); false if no sample.
  bool window(double t0, double t1, double& speed, double& track, int& n,
              const std::vector<double>* tracks = nullptr) const;
  /// Per epoch of hist_, its track without what the wheel's corrections after `anchor` added to it.
  std::vector<double> clean_tracks(double anchor) const;
  bool shares_ = false;  ///< slip_detect without forward_delay: the wheel's share is taken out
  Eigen::Matrix<double, 1, 9> pending_a_ = Eigen::Matrix<double, 1, 9>::Zero();
  double share_anchor_ = 0.0;
  /// The change D of the window ending at t (after the warm-up, with clean history and both windows sampled).
  struct Change {
    double d = 0.0;          ///< D [m/s]
    double v_b = 0.0;        ///< the wheel's speed of the older window, divided by the scale
    double track_b = 0.0;    ///< the IMU track there
    double speed_now = 0.0;  ///< v_b plus the IMU's change: what the IMU says the speed is now (the newer window)
    double speed_last = 0.0; ///< the same at the last epoch
    double speed_max = 0.0;  ///< the larger of the two
    double u_a = 0.0;        ///< the wheel's raw speed of the newer window
    int n_b = 0;             ///< samples of the older window
    double track_shift = 0.0;  ///< the raw track's last value minus the clean one (the wheel's share)
  };
  std::optional<Change> change_over_window(double t, double scale) const;
  void check_onset(double t, double scale, double scale_var, WheelSlipVerdict& v);
  /// slip_watch: reports a change at the peak of |D| (a step or ramp is then seen whole), then tests only windows
  /// after it.
  void check_change(double t, double scale, WheelSlipVerdict& v);
  void check_recovery(double t, double scale, WheelSlipVerdict& v);
  /// slip_watch, while a stuck wheel is held: it ends when the wheel turns again, or the IMU says the vehicle stands,
  /// or after slip_max_time.
  void check_unstuck(double t, double scale, double speed, WheelSlipVerdict& v);
  /// slip_watch: a zero reading while the prior's forward speed says the vehicle moves; true when found.
  bool check_stuck(double t, double scale, double speed, WheelSlipVerdict& v);
  /// The last epoch's mean reading divided by the scale; none without samples.
  std::optional<double> last_reading(double scale) const;
  void learn_spread(double d);
  double threshold(double speed) const;

  const WheelConfig& cfg_;
  std::deque<Epoch> hist_;
  WheelHealth health_ = WheelHealth::kOk;
  double var_d_;                 ///< learnt variance of D
  double var_d_start_;           ///< its start from the configured noise, also its ceiling
  double var_wheel_;             ///< learnt per-sample wheel noise variance
  double valid_from_ = -1e300;   ///< D is tested only on windows after this time (the last change or slip's end)
  // The slip in progress: when it began, and the IMU-carried speed's anchor (the last epoch before the change).
  double t_onset_ = 0.0, t_ref_ = 0.0, track_ref_ = 0.0, v_ref_ = 0.0, var_ref_ = 0.0, scale_before_ = 1.0;
  double var_anchor_ = 0.0;  ///< var_ref_ without the scale's uncertainty
  double watched_ = 0.0;     ///< seconds watched since the start (the warm-up)
  // The scale before the first of a series of slips (the one LiDAR / UWB taught): when the wheel's ratio comes
  // back to it, it is restored rather than re-learnt from the IMU.
  double baseline_ = 1.0, baseline_var_ = 0.0;
  bool relearnt_ = false;
  bool held_stuck_ = false;  ///< the stuck wheel in progress was found by check_stuck (released by check_unstuck)
  std::optional<Change> peak_;  ///< slip_watch: the largest |D| beyond the threshold so far
};

}  // namespace liuw
