// Surface roughness of the roadway: a deterministic, spatially correlated deviation of every surface from its ideal
// plane or cylinder (rock, shotcrete, mesh), so that the same surface point is off by the same amount from every
// viewpoint (unlike range noise, which is drawn per ray). Real mine walls are rough at the centimetre level; the
// LiDAR's plane fits (lidar.plane_threshold) must cope with it.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace liuw::sim {

/// A zero-mean Gaussian-like field h(p) over world positions: 3-D value noise, N(0, 1) values on a cubic lattice of
/// spacing `scale` (tilted and offset against G by a fixed rotation), interpolated with smoothstep weights and
/// normalised so that its standard deviation over space, and over any plane, is `std`. h is continuous; its
/// correlation is 0.67 at half a `scale`, 0.19 at one and 0 beyond two.
class SurfaceRoughness {
 public:
  /// The smallest correlation length (lattice cell) [m]; the scenario reader asks the same of lidar.roughness_scale.
  static constexpr double kMinScale = 1e-3;
  /// Throws std::invalid_argument for std > 0 with scale < kMinScale.
  SurfaceRoughness(double std, double scale, uint64_t seed);
  bool enabled() const { return std_ > 0.0; }
  /// The surface's deviation at p [m], positive away from the sensor's side (the face recedes: a longer range).
  double offset(const Eigen::Vector3d& p) const;

 private:
  /// The lattice value at integer cell (i, j, k): N(0, 1), a pure function of (seed, i, j, k).
  double lattice(int64_t i, int64_t j, int64_t k) const;
  double std_, scale_;
  uint64_t seed_;
  double norm_;  ///< 1 / the interpolation's own standard deviation (value noise is smoother than its lattice)
  Eigen::Matrix3d R_Q_G_;   ///< the lattice's orientation against G
  Eigen::Vector3d offset_;  ///< the lattice's offset [cells]
};

}  // namespace liuw::sim
