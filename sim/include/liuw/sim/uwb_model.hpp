// A Time Domain P440-like UWB tag: ranges round-robin to the anchors of the cluster whose range sphere (P0, r_max)
// the tag is in (about 10 Hz in total; the first cluster where spheres overlap) with Gaussian noise, a small bias
// (per anchor or global) and positive NLOS outliers (per cluster or global); silent anchors, dropout windows and NLOS
// bursts as faults. A position at 5 Hz by least-squares trilateration of the latest range to each anchor of that
// cluster, as the UWB system's own solver would report it.
#pragma once

#include <optional>
#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/types.hpp"
#include "liuw/sim/scenario.hpp"
#include "liuw/sim/trajectory.hpp"

namespace liuw::sim {

/// What the simulator knows of one range and the filter does not (ground truth, for scoring).
struct RangeTruth {
  int zone = 0;             ///< the anchor's cluster, 1-based (uwb_clusters order; the config's uwb.zones)
  double true_range = 0.0;  ///< |tag - anchor| [m]
  bool nlos = false;        ///< an NLOS outlier was added
};

struct UwbData {
  std::vector<UwbRange> ranges;
  std::vector<RangeTruth> range_truth;  ///< one per range, in the same order
  std::vector<UwbPosition> positions;
};

/// Gauss-Newton least squares for the point whose distances to `anchors` best match `ranges` (>= 3 anchors),
/// started at `guess`. Returns nothing if it does not converge.
std::optional<Eigen::Vector3d> trilaterate(const std::vector<Eigen::Vector3d>& anchors,
                                           const std::vector<double>& ranges, const Eigen::Vector3d& guess);

UwbData simulate_uwb(const Scenario& scenario, const Trajectory& trajectory, double duration);

}  // namespace liuw::sim
