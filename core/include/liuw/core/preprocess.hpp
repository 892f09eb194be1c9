// Scan preprocessing: point stride, blind and maximum range, and voxel downsampling (the point nearest each
// voxel centre is kept, so that every kept point retains its own firing time for the deskew).
#pragma once

#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/types.hpp"

namespace liuw {

/// Filtered and downsampled copy of scan.points.
std::vector<LidarPoint> preprocess_scan(const LidarScan& scan, const LidarConfig& config);

}  // namespace liuw
