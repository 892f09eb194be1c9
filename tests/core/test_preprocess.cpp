// preprocess_scan against a brute-force reference: stride, blind and maximum range, and one point per voxel (the
// one nearest the voxel centre, the first of equals), each keeping its own firing time.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include "floor_int.hpp"  // core/src: the integer floor of the voxel keys
#include "liuw/core/preprocess.hpp"

using namespace liuw;

namespace {

LidarScan random_scan(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-30.0f, 30.0f);
  LidarScan scan;
  for (int i = 0; i < n; ++i) {
    LidarPoint p;
    p.p_L = Eigen::Vector3f(u(rng), u(rng), 0.2f * u(rng));
    if (i % 50 == 0) p.p_L *= 0.01f;  // inside the blind radius
    if (i % 97 == 0) p.p_L.x() = std::nanf("");
    p.dt = 1e-5f * static_cast<float>(i);
    p.ring = static_cast<uint16_t>(i % 32);
    scan.points.push_back(p);
  }
  return scan;
}

/// The reference: a map from voxel to the kept point, by plain loops.
std::vector<LidarPoint> brute_force(const LidarScan& scan, const LidarConfig& c) {
  std::map<std::tuple<long, long, long>, LidarPoint> best;
  std::vector<std::tuple<long, long, long>> order;
  for (size_t i = 0; i < scan.points.size(); i += static_cast<size_t>(c.point_stride)) {
    const LidarPoint& p = scan.points[i];
    const double r = p.p_L.cast<double>().norm();
    if (!(r >= c.blind && r <= c.max_range)) continue;
    // Distances in voxel units, in float as the points are (so that near-ties resolve as in the code).
    const float inv = static_cast<float>(1.0 / c.voxel_size);
    const Eigen::Vector3f f = p.p_L * inv;
    const auto key = std::make_tuple(static_cast<long>(std::floor(f.x())), static_cast<long>(std::floor(f.y())),
                                     static_cast<long>(std::floor(f.z())));
    const Eigen::Vector3f centre(std::get<0>(key) + 0.5f, std::get<1>(key) + 0.5f, std::get<2>(key) + 0.5f);
    auto it = best.find(key);
    if (it == best.end()) {
      best[key] = p;
      order.push_back(key);
    } else if ((it->second.p_L * inv - centre).squaredNorm() > (f - centre).squaredNorm()) {
      it->second = p;
    }
  }
  std::vector<LidarPoint> out;
  for (const auto& k : order) out.push_back(best[k]);
  return out;
}

}  // namespace

TEST(Preprocess, MatchesBruteForceVoxelSelection) {
  const LidarScan scan = random_scan(20000, 4);
  LidarConfig c;
  c.point_stride = 3;
  c.blind = 0.5;
  c.max_range = 35.0;
  c.voxel_size = 1.3;
  const std::vector<LidarPoint> got = preprocess_scan(scan, c);
  const std::vector<LidarPoint> want = brute_force(scan, c);
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].p_L, want[i].p_L) << i;
    EXPECT_EQ(got[i].dt, want[i].dt) << "each kept point keeps its own firing time";
    EXPECT_EQ(got[i].ring, want[i].ring);
  }
}

TEST(Preprocess, NoVoxelKeepsEveryStridedPointInRange) {
  const LidarScan scan = random_scan(1000, 5);
  LidarConfig c;
  c.point_stride = 2;
  c.voxel_size = 0.0;
  size_t expected = 0;
  for (size_t i = 0; i < scan.points.size(); i += 2) {
    const float r = scan.points[i].p_L.norm();
    expected += (r >= c.blind && r <= c.max_range) ? 1 : 0;
  }
  const auto got = preprocess_scan(scan, c);
  EXPECT_EQ(got.size(), expected);
  for (const auto& p : got) EXPECT_TRUE(p.p_L.allFinite());
}

// One output buffer and the thread's reused cell table over scans of very different cell counts: the table grows,
// and cells of an earlier scan must not leak into the next one.
TEST(Preprocess, ReusedBufferAndCellTableOverScansOfDifferentSizesAndThreadCounts) {
  LidarConfig c;  // stride 2, 0.4 m voxels
  std::vector<LidarPoint> out(5);
  for (const auto& [n, seed] : {std::pair<int, unsigned>{3000, 7}, {60000, 8}, {500, 9}, {28000, 10}}) {
    const LidarScan scan = random_scan(n, seed);
    const std::vector<LidarPoint> want = brute_force(scan, c);
    for (int threads : {1, 2, 0}) {  // the keys on threads, the same selection
      preprocess_scan(scan, c, out, threads);
      ASSERT_EQ(out.size(), want.size()) << n;
      for (size_t i = 0; i < out.size(); ++i) {
        ASSERT_EQ(out[i].p_L, want[i].p_L) << n << " " << i << " threads " << threads;
        ASSERT_EQ(out[i].dt, want[i].dt) << n << " " << i;
      }
    }
  }
}

TEST(Preprocess, IntegerFloorEqualsStdFloor) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-3000.0f, 3000.0f);
  std::vector<float> values = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, -0.5f, 1e-30f, -1e-30f, 16777216.0f, -16777217.0f,
                               8388607.5f, -8388607.5f, 1e12f, -1e12f, std::nextafter(1.0f, 0.0f),
                               std::nextafter(-1.0f, 0.0f), std::nextafter(-1.0f, -2.0f)};
  for (int i = 0; i < 200000; ++i) values.push_back(u(rng));
  for (int i = -1000; i <= 1000; ++i) values.push_back(static_cast<float>(i) * 0.25f);
  for (float v : values) ASSERT_EQ(detail::floor_int(v), static_cast<int64_t>(std::floor(v))) << v;
}
