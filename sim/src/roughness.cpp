#include "liuw/sim/roughness.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "liuw/sim/random.hpp"

namespace liuw::sim {

namespace {

double smoothstep(double u) {
  return u * u * (3.0 - 2.0 * u);
}

/// E[(1 - s)^2 + s^2] over u ~ U(0, 1), s = smoothstep(u): the variance one interpolated axis keeps. Closed form:
/// E[s(1 - s)] = E[s] - E[s^2] = 1/2 - 13/35 = 9/70, so E = 1 - 2 * 9/70 = 26/35.
constexpr double kAxisVariance = 26.0 / 35.0;

}  // namespace

SurfaceRoughness::SurfaceRoughness(double std, double scale, uint64_t seed)
    : std_(std),
      scale_(scale),
      seed_(seed),
      norm_(1.0 / std::sqrt(kAxisVariance * kAxisVariance * kAxisVariance)),
      // A fixed, generic orientation and offset of the lattice: a roadway's floor and walls lie on planes such as
      // z = 0 or y = 2.25, which an axis-aligned lattice of 0.25 m would contain, and there one axis's fraction is
      // fixed and the std is off by up to 16 %. Tilted, every face sees all fractions, hence the std of space.
      R_Q_G_(Eigen::AngleAxisd(0.9, Eigen::Vector3d(1.0, 2.0, 3.0).normalized()).toRotationMatrix()),
      offset_(0.31, 0.47, 0.73) {
  if (std_ > 0.0 && !(scale_ >= kMinScale)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "lidar.roughness_scale must be >= %g m (got %g)", kMinScale, scale_);
    throw std::invalid_argument(buf);
  }
}

double SurfaceRoughness::lattice(int64_t i, int64_t j, int64_t k) const {
  // Two uniforms from the cell's hash, then Box-Muller: the field is stateless (any cell, any order, any thread),
  // so no engine and std::normal_distribution, whose state would have to be built per lookup (8 per point).
  const uint64_t cell = static_cast<uint64_t>(i) * 0x9E3779B97F4A7C15ULL ^
                        static_cast<uint64_t>(j) * 0xC2B2AE3D27D4EB4FULL ^
                        static_cast<uint64_t>(k) * 0x165667B19E3779F9ULL;
  const uint64_t h1 = derive_seed(seed_, Stream::kWorld, cell);
  const uint64_t h2 = derive_seed(h1, Stream::kWorld, 1);
  const double u1 = (static_cast<double>(h1 >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(h2 >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

double SurfaceRoughness::offset(const Eigen::Vector3d& p) const {
  if (!enabled()) return 0.0;
  const Eigen::Vector3d q = R_Q_G_ * (p / scale_) + offset_;  // in lattice cells
  const double fx = std::floor(q.x()), fy = std::floor(q.y()), fz = std::floor(q.z());
  const auto i0 = static_cast<int64_t>(fx), j0 = static_cast<int64_t>(fy), k0 = static_cast<int64_t>(fz);
  const double sx = smoothstep(q.x() - fx), sy = smoothstep(q.y() - fy), sz = smoothstep(q.z() - fz);
  double h = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
    const double w = (di ? sx : 1.0 - sx) * (dj ? sy : 1.0 - sy) * (dk ? sz : 1.0 - sz);
    h += w * lattice(i0 + di, j0 + dj, k0 + dk);
  }
  return std_ * norm_ * h;
}

}  // namespace liuw::sim
