// Initialisation from the stationary start: gravity and gyro bias from the mean of `init.stationary_time`
// seconds of IMU at rest; roll and pitch from gravity, yaw and position from the configuration (the surveyed
// start), the prior covariance from the init stds and the estimated extrinsics' stds. The accelerometer's units are
// checked against imu.gravity (an IMU that reports in g is recognised and scaled, anything else implausible stops).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/filter_state.hpp"
#include "liuw/core/types.hpp"

namespace liuw {

/// The accelerometer's magnitude at rest is implausible for imu.gravity (wrong units, a broken IMU): the run stops.
class ImuUnitsError : public std::runtime_error {
 public:
  explicit ImuUnitsError(const std::string& what);
};

/// Standard gravity [m/s^2]: the factor of an accelerometer that reports in g.
constexpr double kStandardGravity = 9.80665;

class StaticInitializer {
 public:
  enum class Status {
    kWaiting,  ///< not enough samples yet
    kMoving,   ///< the window was not at rest; its older half was dropped
    kDone      ///< `result()` holds the initial belief
  };

  /// `config` must outlive the initializer.
  explicit StaticInitializer(const Config& config);
  /// Adds one raw IMU sample (time-ordered, as the driver gave it) and tries to initialise from the window.
  /// Throws ImuUnitsError when the window is at rest and |accel| x accel_scale() is further than
  /// imu.gravity_tolerance from imu.gravity.
  Status add(const ImuSample& sample);
  /// The factor every accelerometer sample must be multiplied with (valid after kDone): imu.accel_scale when
  /// given; otherwise kStandardGravity when |accel| at rest was about 1 (g units), else 1.
  double accel_scale() const { return accel_scale_; }
  /// True when accel_scale() was detected (g units) rather than given.
  bool accel_scale_detected() const { return accel_scale_detected_; }
  /// " (t) from N IMU samples: |g|=... gyro bias=...", for the log.
  std::string summary() const;
  /// The warning for a detected scale: "the accelerometer reports in g (|accel| at rest 1.0003): ...".
  std::string units_note() const;
  /// The initial belief (valid after kDone), at the time of the last sample of the window.
  const FilterState& result() const { return result_; }
  /// Number of samples and mean specific-force magnitude (scaled) of the window that initialised.
  size_t samples_used() const { return samples_used_; }
  double gravity_norm() const { return gravity_norm_; }
  /// The window's last sample, scaled: the IMU input at the initial time.
  const ImuSample& last_sample() const { return last_sample_; }

 private:
  Status try_init();
  double choose_accel_scale(double norm_at_rest);
  void check_gravity(double norm_at_rest, size_t n) const;
  const Config& cfg_;
  std::vector<ImuSample> window_;
  FilterState result_;
  ImuSample last_sample_;
  size_t samples_used_ = 0;
  double gravity_norm_ = 0.0;
  double accel_scale_ = 1.0;
  bool accel_scale_detected_ = false;
};

}  // namespace liuw
