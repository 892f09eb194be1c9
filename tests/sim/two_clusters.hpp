// A tiny scenario with two UWB anchor clusters, shared by the sim tests.
#pragma once

#include "liuw/sim/scenario.hpp"

namespace liuw::sim {

// A plain straight roadway along +x; the tag passes cluster 1 (a sphere of 6 m around x = 10 m) and cluster 2
// (around x = 30 m, 30 % NLOS, two anchors with their own bias), no coverage between them. 27 s of data.
inline Scenario two_cluster_scenario() {
  return parse_scenario(R"(
name: two_clusters
tunnel:
  start: [0, 0, 0]
  segments: [{type: straight, length: 60}]
  structure: []
motion: {p_G_I: [4, 0, 0.971], speed: 1.5, still_start: 0.5, accel_time: 0.5, travel: 36}
lidar: {azimuth_step_deg: 4.0}
uwb:
  anchors:
    - {id: 100, position: [8, 1.7, 2.2]}
    - {id: 101, position: [12, 1.7, 2.2], bias: 0.07}
    - {id: 102, position: [12, -1.5, 2.2]}
  sphere_center: [10, 0, 2]
  sphere_radius: 6
  clusters:
    - center: [30, 0, 2]
      radius: 6
      nlos_prob: 0.3
      anchors:
        - {id: 200, position: [28, 1.7, 2.2], bias: 0.05}
        - {id: 201, position: [32, 1.7, 2.2], bias: -0.03}
        - {id: 202, position: [32, -1.5, 2.2]}
        - {id: 203, position: [28, -1.5, 0.1]}
)",
                        "two_clusters.yaml");
}

}  // namespace liuw::sim
