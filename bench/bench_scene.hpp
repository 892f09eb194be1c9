// Synthetic scenes shared by the micro-benchmarks: a rectangular mine roadway (5 m wide, 4 m high) with rib
// plates every 5 m (they constrain the motion along the tunnel), closed by end walls, and an RS-32-pattern
// scan of it (32 rings from -25 to +15 deg, 0.4 deg azimuth steps: 28,800 rays, 0.1 s sweep).
// Everything is deterministic (fixed seeds), so runs compare.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "liuw/core/lidar_model.hpp"
#include "liuw/core/types.hpp"

namespace liuw::bench {

struct Tunnel {
  double length = 100.0;  ///< x in [0, length]
  double half_width = 2.5, height = 4.0;
  double rib_spacing = 5.0, rib_depth = 1.0;
};

/// One ray hit: the point in G and the plane it lies on.
struct Hit {
  Eigen::Vector3d p_G = Eigen::Vector3d::Zero();
  Plane plane;
};

/// First surface hit by the ray o + t d (|d| = 1), t in (0, max_range]; false if none.
bool raycast(const Tunnel& tunnel, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range, Hit& hit);

/// Points on every surface of the tunnel on a jittered grid of `spacing` (the map's density: a 1 m map voxel
/// holds at most 20 points, i.e. about 0.22 m spacing).
std::vector<Eigen::Vector3f> surface_points(const Tunnel& tunnel, double spacing, std::mt19937& rng);

/// The RS-32-pattern scan from the LiDAR pose T_G_L: 28,800 rays with per-point time dt over scan_period,
/// range noise of noise_std. Hits (in G, with their planes) are returned too when `hits` is given.
LidarScan rs32_scan(const Tunnel& tunnel, const Eigen::Isometry3d& T_G_L, double noise_std, std::mt19937& rng,
                    std::vector<Hit>* hits = nullptr, double scan_period = 0.1);

/// A deterministic random subset of n indices of [0, total).
std::vector<size_t> random_subset(size_t total, size_t n, std::mt19937& rng);

}  // namespace liuw::bench
