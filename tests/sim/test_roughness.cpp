// The roadway's surface roughness (lidar.roughness): a field of the world, not of the ray. Its statistics against
// the configured std and correlation length, and in simulated scans: a flat floor's points deviate from it by that
// std, and the same floor spot seen from two poses deviates by the same amount (unlike range noise).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "liuw/sim/lidar_model.hpp"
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
  double sum = 0.0, sum2 = 0.0, near_xy = 0.0, near_d2 = 0.0, far_xy = 0.0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const Eigen::Vector3d d = Eigen::Vector3d(dir(rng), dir(rng), dir(rng)).normalized();
    const double a = h.offset(p), b = h.offset(p + 0.005 * d), c = h.offset(p + 8.0 * scale * d);
    sum += a, sum2 += a * a;
    near_xy += a * b, near_d2 += (a - b) * (a - b);
    far_xy += a * c;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(std::sqrt(var), sd, 0.03 * sd);  // the normalisation (22/35 would give 1.28 sd, none 0.64 sd)
  EXPECT_LT(std::abs(mean), 0.03 * sd);
  EXPECT_GT(near_xy / n / var, 0.99);  // continuous: 5 mm apart, nearly the same
  EXPECT_LT(std::sqrt(near_d2 / n), 0.1 * sd);
  EXPECT_LT(std::abs(far_xy / n / var), 0.05);  // 8 correlation lengths apart: independent
  EXPECT_EQ(h.offset(Eigen::Vector3d(1.0, 2.0, 3.0)), h.offset(Eigen::Vector3d(1.0, 2.0, 3.0)));
  const SurfaceRoughness off(0.0, scale, 7);
  EXPECT_FALSE(off.enabled());
  EXPECT_EQ(off.offset(Eigen::Vector3d(1.0, 2.0, 3.0)), 0.0);
}

struct FloorPoint {
  Eigen::Vector3d p_G;  ///< the point in G, from the true pose at its firing time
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
    if (std::abs(p_G.z()) < 0.12 && (p_G - o_G).head<2>().norm() < 4.0 && std::abs(p_G.y()) < 1.2) out.push_back({p_G});
  }
  return out;
}

Scenario flat_floor_scenario(double roughness) {
  Scenario sc = default_scenario();
  sc.noise_free = true;  // no range noise, no dropout: only the roughness moves a point
  sc.lidar.roughness = roughness;
  return sc;
}

TEST(SurfaceRoughness, IsTheSameSpotFromEveryPoseInSimulatedScans) {
  const double sd = 0.03;
  const Scenario smooth = flat_floor_scenario(0.0), rough = flat_floor_scenario(sd);
  // At rest (the first sweep) and from the first pose 1 cm or more on (accelerating after 5 s at rest), so that the
  // rings of the floor overlap while every ray is a different one.
  const Trajectory traj(rough);
  size_t k = 50;
  while (traj.state(0.1 * static_cast<double>(k)).p_G_I.x() - traj.state(0.0).p_G_I.x() < 0.01) ++k;
  ASSERT_LT(k, 80u);
  const auto a = floor_points(rough, 0), b = floor_points(rough, k);
  const auto flat = floor_points(smooth, 0);
  ASSERT_GT(a.size(), 150u);
  ASSERT_GT(flat.size(), 150u);
  double flat_max = 0.0, dev2 = 0.0;
  for (const auto& p : flat) flat_max = std::max(flat_max, std::abs(p.p_G.z()));
  for (const auto& p : a) dev2 += p.p_G.z() * p.p_G.z();
  EXPECT_LT(flat_max, 1e-6);                               // smooth: on the floor
  EXPECT_NEAR(std::sqrt(dev2 / a.size()), sd, 0.25 * sd);  // rough: off it by about the std
  // The same floor spot (within 1.5 cm horizontally) in the two sweeps: the same deviation, to the field's slope.
  double diff2 = 0.0;
  int pairs = 0;
  for (const auto& p : a)
    for (const auto& q : b)
      if ((p.p_G - q.p_G).head<2>().norm() < 0.015) {
        diff2 += (p.p_G.z() - q.p_G.z()) * (p.p_G.z() - q.p_G.z());
        ++pairs;
      }
  ASSERT_GT(pairs, 40);
  EXPECT_LT(std::sqrt(diff2 / pairs), 0.2 * sd);  // independent range noise of sd would give 1.41 sd
}

}  // namespace
}  // namespace liuw::sim
