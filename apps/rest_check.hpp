// Is the robot at rest at a given time of a recording? `liuw run --start S` needs the answer before it starts the
// filter at S, because the filter starts from rest (gravity and gyro bias from init.stationary_time seconds of
// IMU, zero velocity).
//
// The test is the static initialiser's (core/static_initializer.hpp, run here on the recorded samples): over the
// IMU samples from the start time until they span init.stationary_time, the standard deviation of |accel| about
// the norm of the mean accel must be at most init.max_accel_std. That alone passes a robot cruising at constant speed on a smooth floor, so when wheel
// samples cover the interval their speed must also stay below max_wheel_speed.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "liuw/core/types.hpp"

namespace liuw::apps {

struct RestTest {
  double stationary_time = 1.0;  ///< init.stationary_time [s]
  double max_accel_std = 0.2;    ///< init.max_accel_std [m/s^2]
  double max_wheel_speed = 0.05; ///< |v_W| of a wheel odometer at rest, with its noise [m/s]
};

/// The test at one start time.
struct RestVerdict {
  bool at_rest = false;
  std::size_t imu_samples = 0;   ///< in the tested interval
  double accel_std = 0.0;        ///< the initialiser's statistic [m/s^2]
  std::size_t wheel_samples = 0; ///< in the tested interval (0: wheel not tested)
  double wheel_speed_max = 0.0;  ///< [m/s]
  std::string reason;            ///< why not at rest ("" when at rest)
};

/// Tests the interval that starts at the first IMU sample at or after `t` (`imu` and `wheel` sorted by time).
RestVerdict test_rest(const std::vector<ImuSample>& imu, const std::vector<WheelSample>& wheel, double t,
                      const RestTest& test);

/// The start times (IMU sample stamps) that pass the test, as maximal runs of consecutive samples:
/// any IMU stamp in [first_start, last_start] is a valid start; the rest itself lasts until
/// last_start + stationary_time.
struct RestInterval {
  double first_start = 0.0, last_start = 0.0;
};
std::vector<RestInterval> rest_intervals(const std::vector<ImuSample>& imu, const std::vector<WheelSample>& wheel,
                                         const RestTest& test);

/// The valid start time nearest to `t` among `intervals` (nullopt when there is none).
std::optional<double> nearest_rest_start(const std::vector<RestInterval>& intervals, double t);

}  // namespace liuw::apps
