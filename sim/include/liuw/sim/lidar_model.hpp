// A RoboSense RS-32-like spinning LiDAR: 32 rings at the RS-32's calibrated vertical angles, the RS-32 firing
// timing (one block every 55.52 us at the native 0.2 deg azimuth step, channels fired in pairs 2.88 us apart), each
// point cast from the true LiDAR pose at its own firing time. Returns follow a radiometric model:
//   P = rho cos(incidence) / r^2 * exp(-2 alpha r)   >=   P_th = rho_ref / r_ref^2
// (rho_ref = 20 % seen head-on at r_ref = 200 m in clear air; alpha = dust extinction), with a hard dust cap,
// random dropout and Gaussian range noise; no-return rays are omitted.
#pragma once

#include <array>
#include <cstdint>

#include "liuw/core/types.hpp"
#include "liuw/sim/roughness.hpp"
#include "liuw/sim/scenario.hpp"
#include "liuw/sim/trajectory.hpp"
#include "liuw/sim/world.hpp"

namespace liuw::sim {

/// The RS-32's vertical angles [deg], ring 0 = lowest.
extern const std::array<double, 32> kRs32ElevationDeg;
/// Firing offset of ring r after the start of its block [s].
double rs32_channel_offset(int ring);
/// Time between two azimuth steps [s]: 55.52 us per 0.2 deg.
double block_period(double azimuth_step_deg);

/// Counts of what the points of one scan hit (for the degeneracy report).
struct ScanStats {
  size_t rays = 0, points = 0;
  size_t kind[4] = {0, 0, 0, 0};  ///< indexed by SurfaceKind
  /// Sum of n n^T over the points' true surface normals in G: the translational information of point-to-plane
  /// matching. Its smallest eigenvalue is ~0 in the plain inner tunnel (degenerate along the axis).
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
};

class LidarModel {
 public:
  LidarModel(const Scenario& scenario, const World& world, const Trajectory& trajectory);

  /// Number of sweeps in [0, duration) (a sweep is emitted only if it ends before `duration`).
  size_t num_scans(double duration) const;
  /// Relative start time of sweep k [s].
  double scan_start(size_t k) const { return static_cast<double>(k) / lidar_.rate; }
  /// Sweep k: t_start absolute (scenario t0 + relative), points in L with dt from t_start. Thread-safe.
  LidarScan scan(size_t k, ScanStats* stats = nullptr) const;

 private:
  const World& world_;
  const Trajectory& traj_;
  LidarSpec lidar_;
  uint64_t seed_;
  double t0_;
  bool noise_free_;
  SurfaceRoughness roughness_;  ///< part of the world, so kept by noise_free
  size_t n_azimuth_;
  double dt_block_, p_threshold_;
  std::array<Eigen::Vector3d, 32> unit_el_;  // (cos el, 0, sin el) per ring
};

}  // namespace liuw::sim
