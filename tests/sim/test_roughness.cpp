// The roadway's surface roughness (lidar.roughness): a field of the world, not of the ray. Its statistics against
// the configured std and an independent correlation function, on the roadway's axis-aligned faces too, and in
// simulated sweeps from two poses 1 m apart: each floor point lies below the floor by the field at its ray's ideal
// hit (a field of the sensor frame, or noise per ray, would not).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "liuw/sim/lidar_model.hpp"
#include "liuw/sim/random.hpp"
#include "liuw/sim/roughness.hpp"
#include "liuw/sim/scenario.hpp"
#include "liuw/sim/trajectory.hpp"
#include "liuw/sim/world.hpp"

namespace liuw::sim {
namespace {

TEST(SurfaceRoughness, HasTheConfiguredStdAndCorrelationLength) {
  const double sd = 0.03, scale = 0.25;
  const SurfaceRoughness h(sd, scale, 7);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  std::normal_distribution<double> dir(0.0, 1.0);
  // The correlation of smoothstep value noise at 0.5, 1 and 2 lattice cells in a random direction, from an
  // independent implementation (numpy, 400k samples): 0.666, 0.186, 0.000.
  const double lags[3] = {0.5, 1.0, 2.0}, want[3] = {0.666, 0.186, 0.0};
  double sum = 0.0, sum2 = 0.0, cross[3] = {0.0, 0.0, 0.0}, near_d2 = 0.0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const Eigen::Vector3d d = Eigen::Vector3d(dir(rng), dir(rng), dir(rng)).normalized();
    const double a = h.offset(p), b = h.offset(p + 0.005 * d);
    sum += a, sum2 += a * a, near_d2 += (a - b) * (a - b);
    for (int l = 0; l < 3; ++l) cross[l] += a * h.offset(p + lags[l] * scale * d);
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(std::sqrt(var), sd, 0.03 * sd);  // the normalisation (22/35 would give 1.28 sd, none 0.64 sd)
  EXPECT_LT(std::abs(mean), 0.03 * sd);
  EXPECT_LT(std::sqrt(near_d2 / n), 0.1 * sd);  // continuous: 5 mm apart, nearly the same
  for (int l = 0; l < 3; ++l) EXPECT_NEAR(cross[l] / n / var, want[l], 0.03) << "lag " << lags[l] << " cells";
  EXPECT_EQ(h.offset(Eigen::Vector3d(1.0, 2.0, 3.0)), h.offset(Eigen::Vector3d(1.0, 2.0, 3.0)));
  const SurfaceRoughness off(0.0, scale, 7);
  EXPECT_FALSE(off.enabled());
  EXPECT_EQ(off.offset(Eigen::Vector3d(1.0, 2.0, 3.0)), 0.0);
  EXPECT_THROW(SurfaceRoughness(sd, 1e-9, 7), std::invalid_argument);
}

// A roadway's faces lie on planes like z = 0 or y = 2.25 (multiples of 0.25 m): the std holds on them too (an
// axis-aligned lattice would give 1.16 sd there).
TEST(SurfaceRoughness, HasTheConfiguredStdOnTheRoadwaysFaces) {
  const double sd = 0.03, scale = 0.25;
  const SurfaceRoughness h(sd, scale, 11);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 300.0), v(-2.0, 2.0);
  for (int face = 0; face < 2; ++face) {
    double sum2 = 0.0;
    const int n = 40000;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p =
          face == 0 ? Eigen::Vector3d(u(rng), v(rng), 0.0) : Eigen::Vector3d(u(rng), 2.25, v(rng));
      sum2 += h.offset(p) * h.offset(p);
    }
    EXPECT_NEAR(std::sqrt(sum2 / n), sd, 0.04 * sd) << (face == 0 ? "floor z = 0" : "wall y = 2.25");
  }
}

struct FloorPoint {
  Eigen::Vector3d p_G;  ///< the point in G, from the true pose at its firing time
  Eigen::Vector3d o_G;  ///< the LiDAR's origin in G then
};

/// The floor points of sweep k: within 0.12 m of the flat floor (z = 0), within 4 m of the LiDAR and 1.2 m of the
/// roadway's centre line (away from the cabinets and props at the walls).
std::vector<FloorPoint> floor_points(const Scenario& sc, size_t k) {
  const Trajectory traj(sc);
  const World world(sc.tunnel, sc.seed);
  const LidarModel lidar(sc, world, traj);
  const LidarScan scan = lidar.scan(k);
  const double t0 = lidar.scan_start(k);
  const Eigen::Matrix3d R_I_L = sc.lidar.extrinsic.q_I_X.toRotationMatrix();
  std::vector<FloorPoint> out;
  for (const LidarPoint& p : scan.points) {
    const TrueState s = traj.state(t0 + static_cast<double>(p.dt));
    const Eigen::Vector3d o_G = s.p_G_I + s.R_G_I * sc.lidar.extrinsic.p_I_X;
    const Eigen::Vector3d p_G = s.R_G_I * (R_I_L * p.p_L.cast<double>() + sc.lidar.extrinsic.p_I_X) + s.p_G_I;
    if (std::abs(p_G.z()) < 0.12 && (p_G - o_G).head<2>().norm() < 4.0 && std::abs(p_G.y()) < 1.2)
      out.push_back({p_G, o_G});
  }
  return out;
}

Scenario flat_floor_scenario(double roughness) {
  Scenario sc = default_scenario();
  sc.noise_free = true;  // no range noise, no dropout: only the roughness moves a point
  sc.lidar.roughness = roughness;
  return sc;
}

TEST(SurfaceRoughness, IsAFieldOfTheWorldInSimulatedScans) {
  const double sd = 0.03;
  const Scenario smooth = flat_floor_scenario(0.0), rough = flat_floor_scenario(sd);
  const SurfaceRoughness h(sd, rough.lidar.roughness_scale, derive_seed(rough.seed, Stream::kWorld));  // the sim's
  const Trajectory traj(rough);
  // At rest (the first sweep) and from 1 m or more on (10 s: 5 s still, then accelerating to 0.3 m/s).
  ASSERT_GT(traj.state(10.0).p_G_I.x() - traj.state(0.0).p_G_I.x(), 1.0);
  const auto flat = floor_points(smooth, 0);
  ASSERT_GT(flat.size(), 150u);
  double flat_max = 0.0;
  for (const auto& p : flat) flat_max = std::max(flat_max, std::abs(p.p_G.z()));
  EXPECT_LT(flat_max, 1e-5);  // smooth: on the floor
  for (const size_t k : {size_t{0}, size_t{100}}) {
    SCOPED_TRACE("sweep " + std::to_string(k));
    const auto pts = floor_points(rough, k);
    ASSERT_GT(pts.size(), 150u);
    double dev2 = 0.0, model_err = 0.0;
    for (const auto& p : pts) {
      // The ray's hit on the ideal floor; the rough floor recedes there by h, so the point lies h below z = 0.
      const Eigen::Vector3d ray = p.p_G - p.o_G;
      const Eigen::Vector3d ideal = p.o_G + ray * (p.o_G.z() / (p.o_G.z() - p.p_G.z()));
      model_err = std::max(model_err, std::abs(p.p_G.z() + h.offset(ideal)));
      dev2 += p.p_G.z() * p.p_G.z();
    }
    EXPECT_LT(model_err, 2e-5);                               // the world's field, whatever the pose
    EXPECT_NEAR(std::sqrt(dev2 / pts.size()), sd, 0.3 * sd);  // off the floor by about the std
  }
}

}  // namespace
}  // namespace liuw::sim
