// Initialisation from the stationary start: gravity and gyro bias from the mean of `init.stationary_time`
// seconds of IMU at rest; roll and pitch from gravity, yaw and position from the configuration (the surveyed
// start), the prior covariance from the init stds and the estimated extrinsics' stds.
#pragma once

#include <string>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/filter_state.hpp"
#include "liuw/core/types.hpp"

namespace liuw {

class StaticInitializer {
 public:
  enum class Status {
    kWaiting,  ///< not enough samples yet
    kMoving,   ///< the window was not at rest; its older half was dropped
    kDone      ///< `result()` holds the initial belief
  };

  /// `config` must outlive the initializer.
  explicit StaticInitializer(const Config& config);
  /// Adds one IMU sample (time-ordered) and tries to initialise from the window.
  Status add(const ImuSample& sample);
  /// The initial belief (valid after kDone), at the time of the last sample of the window.
  const FilterState& result() const { return result_; }
  /// Number of samples and mean specific-force magnitude of the window that initialised.
  size_t samples_used() const { return samples_used_; }
  double gravity_norm() const { return gravity_norm_; }
  /// The window's last sample: the IMU input at the initial time.
  const ImuSample& last_sample() const { return last_sample_; }

 private:
  Status try_init();
  const Config& cfg_;
  std::vector<ImuSample> window_;
  FilterState result_;
  ImuSample last_sample_;
  size_t samples_used_ = 0;
  double gravity_norm_ = 0.0;
};

}  // namespace liuw
