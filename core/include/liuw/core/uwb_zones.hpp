// The UWB coverage zones (anchor clusters along a roadway; beyond the paper, which has one): each zone is a range
// sphere of eq. (18). A config gives them in one of two forms:
//   uwb.zones: [{center, radius}, ...]           several zones;
//   uwb.sphere_center / uwb.sphere_radius        the one-zone shorthand (radius absent: 21 m, the paper's r_max);
// neither: one zone of radius 21 m around the anchors' centroid (around the origin without anchors). Giving both
// forms is a config error (io/src/config_validate.cpp). An anchor belongs to the zone its `zone` key names
// (1-based), else to the zone whose sphere contains it (the nearest centre when several do); with one zone every
// anchor belongs to it.
#pragma once

#include <vector>

#include "liuw/core/config.hpp"

namespace liuw {

/// The paper's r_max, the radius of a zone whose radius is not given [m].
constexpr double kDefaultZoneRadius = 21.0;

/// The zones of a config (see above), in the order given.
std::vector<UwbZone> uwb_zones(const UwbConfig& config);

/// The 0-based zone of every anchor of config.anchors (in its order), -1 for an anchor in no zone (or whose `zone`
/// key names no zone: validation rejects both).
std::vector<int> anchor_zones(const UwbConfig& config, const std::vector<UwbZone>& zones);

/// The range bias of an anchor: its own `bias`, else uwb.range_bias.
inline double anchor_bias(const UwbConfig& config, const Anchor& anchor) {
  return anchor.bias.value_or(config.range_bias);
}

}  // namespace liuw
