// Scan preprocessing: point stride, blind and maximum range, and voxel downsampling (the point nearest each
// voxel centre is kept, so that every kept point retains its own firing time for the deskew).
#pragma once

#include <vector>

#include "liuw/core/config.hpp"
#include "liuw/core/types.hpp"

namespace liuw {

/// Filtered and downsampled copy of scan.points, written into `out` (its capacity is reused: no allocation per
/// scan once it and the calling thread's cell table are large enough). Kept points are in the order of the first
/// point of their voxel.
/// With threads != 1 the per-point work (range check, voxel key, distance to the voxel centre) is split over
/// threads before the (serial) voxel selection: the same output for any thread count.
void preprocess_scan(const LidarScan& scan, const LidarConfig& config, std::vector<LidarPoint>& out,
                     int threads = 1);
/// The same, returned by value.
std::vector<LidarPoint> preprocess_scan(const LidarScan& scan, const LidarConfig& config);

}  // namespace liuw
