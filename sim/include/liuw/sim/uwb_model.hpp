// A Time Domain P440-like UWB tag: ranges round-robin to the anchors (about 10 Hz in total) with Gaussian noise, a
// small bias and positive NLOS outliers, only while the tag is inside the range sphere (P0, r_max); silent anchors,
// dropout windows and NLOS bursts as faults. A position at 5 Hz by least-squares trilateration of the latest range
// to each anchor, as the UWB system's own solver would report it.
#pragma once

#include <optional>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/types.hpp"
#include "liuw/sim/scenario.hpp"
#include "liuw/sim/trajectory.hpp"

namespace liuw::sim {

struct UwbData {
  std::vector<UwbRange> ranges;
  std::vector<UwbPosition> positions;
};

/// Gauss-Newton least squares for the point whose distances to `anchors` best match `ranges` (>= 3 anchors),
/// started at `guess`. Returns nothing if it does not converge.
std::optional<Eigen::Vector3d> trilaterate(const std::vector<Eigen::Vector3d>& anchors,
                                           const std::vector<double>& ranges, const Eigen::Vector3d& guess);

UwbData simulate_uwb(const Scenario& scenario, const Trajectory& trajectory, double duration);

}  // namespace liuw::sim
