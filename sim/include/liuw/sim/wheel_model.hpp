// The wheel odometer of a differential-drive vehicle: the forward speed of the wheel-frame origin W (the axle
// centre), x of R_G_W^T v_G_W, with a scale error, white noise, slip zones along the drive, slip and stuck-wheel
// fault windows; and the yaw rate (z of the angular velocity in W) with white noise.
#pragma once

#include <vector>

#include "liuw/core/types.hpp"
#include "liuw/sim/scenario.hpp"
#include "liuw/sim/trajectory.hpp"

namespace liuw::sim {

/// The true forward speed of W [m/s].
double true_wheel_speed(const TrueState& s);
/// The factor a slip zone puts on the measured speed at distance u: 1 + slip inside, linear over `ramp` at each end.
double slip_factor(const SlipZone& z, double u);

std::vector<WheelSample> simulate_wheel(const Scenario& scenario, const Trajectory& trajectory, double duration);

}  // namespace liuw::sim
