// An Xsens MTi-G-710-like IMU: exact angular velocity and specific force of the trajectory, plus constant initial
// biases, bias random walks and white noise (discrete std = density * sqrt(rate)). Samples inside an IMU-gap
// fault window are not emitted (the bias walk continues).
#pragma once

#include <vector>

#include "liuw/core/types.hpp"
#include "liuw/sim/scenario.hpp"
#include "liuw/sim/trajectory.hpp"

namespace liuw::sim {

/// Specific force in I of a true state: R_G_I^T (a_G_I - g_G) with g_G = (0, 0, -gravity).
Eigen::Vector3d specific_force(const TrueState& s, double gravity);

/// All IMU samples with relative times in [0, duration) (absolute times in the samples: scenario.t0 + t).
std::vector<ImuSample> simulate_imu(const Scenario& scenario, const Trajectory& trajectory, double duration);

}  // namespace liuw::sim
