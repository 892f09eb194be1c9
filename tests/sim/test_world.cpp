// The analytic ray caster against brute-force ray marching through an inside-the-roadway predicate.
#include <gtest/gtest.h>

#include <random>

#include "liuw/sim/scenario.hpp"
#include "liuw/sim/world.hpp"

namespace liuw::sim {
namespace {

TunnelSpec bent_tunnel() {
  TunnelSpec t;
  t.width = 4.0, t.height = 3.0;
  t.start = Eigen::Vector3d(1.0, 2.0, 0.5);
  t.heading_deg = 20.0;
  t.segments = {{"straight", 12.0, 0, 0, 0.03, false},
                {"arc", 0, 7.0, -120.0, 0, false},
                {"straight", 30.0, 0, 0, -0.05, false}};
  return t;
}

// Inside the roadway (brute force over the segments, using only their end caps and cross-section).
bool inside(const World& w, const Eigen::Vector3d& p) {
  for (const Segment& s : w.segments()) {
    const Eigen::Vector2d xy = p.head<2>();
    if ((xy - s.p0).dot(s.t0) < 0.0 || (xy - s.p1).dot(s.t1) > 0.0) continue;
    double lat, floor;
    if (s.arc) {
      lat = (xy - s.centre).norm() - s.radius, floor = s.z0;
    } else {
      const double a = (xy - s.p0).dot(s.t0);
      lat = (xy - s.p0).dot(Eigen::Vector2d(-s.t0.y(), s.t0.x())), floor = s.z0 + s.grade * a;
    }
    if (std::abs(lat) <= 0.5 * w.width() && p.z() >= floor && p.z() <= floor + w.height()) return true;
  }
  return false;
}

TEST(SimWorld, RayCastMatchesBruteForceMarching) {
  const World world(bent_tunnel(), 1);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0), s(0.0, 1.0);
  int tested = 0, bend = 0;
  for (int i = 0; i < 400; ++i) {
    // A random origin on the centreline, 1.5 m above the floor, and a random direction.
    const double arc = 1.0 + 40.0 * s(rng);
    const Eigen::Vector3d o = world.centreline(arc) + Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), 1.5);
    const Eigen::Vector3d d = Eigen::Vector3d(u(rng), u(rng), 0.4 * u(rng)).normalized();
    ASSERT_TRUE(inside(world, o));
    RayHit hit;
    const bool found = world.cast(o, d, 60.0, world.segment_of(o), hit);
    double t = 0.0;
    while (t < 60.0 && inside(world, o + (t + 1e-3) * d)) t += 1e-3;  // first step outside
    if (t >= 60.0) {
      EXPECT_FALSE(found);
      continue;
    }
    ASSERT_TRUE(found) << "ray " << i;
    EXPECT_NEAR(hit.t, t, 2e-3) << "ray " << i;
    EXPECT_NEAR(hit.normal.norm(), 1.0, 1e-9);
    EXPECT_LE(hit.normal.dot(d), 0.0);  // facing the ray
    bend += hit.kind == SurfaceKind::kBend;
    ++tested;
  }
  EXPECT_GT(tested, 300);
  EXPECT_GT(bend, 10);
}

TEST(SimWorld, CrossCutIsACavityBehindTheWall) {
  Scenario sc = default_scenario();
  const World world(sc.tunnel, sc.seed);
  // The default cross-cut: left wall at x = 6 + 26 = 32 m, 4 m wide, 10 m deep.
  RayHit hit;
  const Eigen::Vector3d o(32.0, 0.0, 1.0);
  ASSERT_TRUE(world.cast(o, Eigen::Vector3d::UnitY(), 60.0, world.segment_of(o), hit));
  EXPECT_NEAR(hit.t, 2.25 + 10.0, 1e-9);
  EXPECT_EQ(hit.kind, SurfaceKind::kStructure);
  // In the plain inner tunnel a sideways ray meets the bare wall (or the pipe on the right wall).
  const Eigen::Vector3d oi = world.centreline(46.0 + 5.0 * M_PI / 2.0 + 100.0) + Eigen::Vector3d(0, 0, 1.0);
  ASSERT_TRUE(world.cast(oi, Eigen::Vector3d::UnitX(), 60.0, world.segment_of(oi), hit));  // heading +y: x = right
  EXPECT_NEAR(hit.t, 2.25, 1e-9);
  EXPECT_EQ(hit.kind, SurfaceKind::kPlain);
  ASSERT_TRUE(world.cast(oi, -Eigen::Vector3d::UnitX(), 60.0, world.segment_of(oi), hit));
  EXPECT_NEAR(hit.t, 2.25, 1e-9);
  // Looking back along the inner tunnel's axis from 100 m in, the bend is beyond the 60 m cap.
  EXPECT_FALSE(world.cast(oi, -Eigen::Vector3d::UnitY(), 60.0, world.segment_of(oi), hit));
  // The back wall behind the start.
  const Eigen::Vector3d os(11.5, 0.0, 1.0);
  ASSERT_TRUE(world.cast(os, -Eigen::Vector3d::UnitX(), 60.0, world.segment_of(os), hit));
  EXPECT_NEAR(hit.t, 5.5, 1e-9);
  EXPECT_EQ(hit.kind, SurfaceKind::kEndWall);
}

}  // namespace
}  // namespace liuw::sim
