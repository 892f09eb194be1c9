// Scan preprocessing (stride, blind / max range, voxel downsampling) against a plain reference written with
// std::map: per voxel the point nearest its centre, voxels in the order of their first point.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <tuple>

#include "floor_int.hpp"  // core/src: the integer floor of the voxel keys
#include "liuw/core/preprocess.hpp"

using namespace liuw;

namespace {

std::vector<LidarPoint> reference(const LidarScan& scan, const LidarConfig& cfg) {
  const size_t stride = static_cast<size_t>(std::max(1, cfg.point_stride));
  std::vector<LidarPoint> out;
  std::map<std::tuple<long, long, long>, size_t> index;
  for (size_t i = 0; i < scan.points.size(); i += stride) {
    const LidarPoint& p = scan.points[i];
    const double r = p.p_L.cast<double>().norm();
    if (!(r >= cfg.blind && r <= cfg.max_range)) continue;
    if (cfg.voxel_size <= 0.0) {
      out.push_back(p);
      continue;
    }
    const Eigen::Vector3d f = p.p_L.cast<double>() / cfg.voxel_size;
    const auto key = std::make_tuple(static_cast<long>(std::floor(f.x())), static_cast<long>(std::floor(f.y())),
                                     static_cast<long>(std::floor(f.z())));
    const Eigen::Vector3d c(std::get<0>(key) + 0.5, std::get<1>(key) + 0.5, std::get<2>(key) + 0.5);
    auto it = index.find(key);
    if (it == index.end()) {
      index[key] = out.size();
      out.push_back(p);
    } else {
      const Eigen::Vector3d kept = out[it->second].p_L.cast<double>() / cfg.voxel_size;
      if ((f - c).squaredNorm() < (kept - c).squaredNorm()) out[it->second] = p;
    }
  }
  return out;
}

LidarScan random_scan(std::mt19937& rng, size_t n, float extent) {
  std::uniform_real_distribution<float> u(-extent, extent), t(0.0f, 0.1f);
  LidarScan scan;
  for (size_t i = 0; i < n; ++i) {
    LidarPoint p;
    p.p_L = Eigen::Vector3f(u(rng), u(rng), 0.3f * u(rng));
    p.dt = t(rng);
    p.ring = static_cast<uint16_t>(i % 32);
    scan.points.push_back(p);
  }
  return scan;
}

void expect_same(const std::vector<LidarPoint>& got, const std::vector<LidarPoint>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].p_L, want[i].p_L) << i;
    EXPECT_EQ(got[i].dt, want[i].dt) << i;
    EXPECT_EQ(got[i].ring, want[i].ring) << i;
  }
}

}  // namespace

TEST(Preprocess, MatchesReferenceOverScansOfDifferentSizes) {
  std::mt19937 rng(3);
  LidarConfig cfg;  // stride 2, blind 0.5, max range 100, 0.4 m voxels
  std::vector<LidarPoint> out;
  // One buffer and the thread's cell table reused over scans of very different cell counts (the table grows, and
  // cells of an earlier scan must not leak into the next one).
  for (const auto& [n, extent] : {std::pair<size_t, float>{3000, 5.0f}, {60000, 60.0f}, {500, 2.0f}, {28000, 20.0f}}) {
    const LidarScan scan = random_scan(rng, n, extent);
    const std::vector<LidarPoint> want = reference(scan, cfg);
    preprocess_scan(scan, cfg, out);
    expect_same(out, want);
    expect_same(preprocess_scan(scan, cfg), want);
  }
}

TEST(Preprocess, StrideRangeLimitsNonFiniteAndNoVoxelFilter) {
  LidarConfig cfg;
  cfg.point_stride = 1;
  cfg.voxel_size = 0.0;
  cfg.blind = 1.0;
  cfg.max_range = 10.0;
  LidarScan scan;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const Eigen::Vector3f& p : {Eigen::Vector3f(0.5f, 0, 0), Eigen::Vector3f(2, 0, 0), Eigen::Vector3f(nan, 0, 0),
                                   Eigen::Vector3f(20, 0, 0), Eigen::Vector3f(0, 3, 0), Eigen::Vector3f(0, 0, 9.9f)}) {
    LidarPoint lp;
    lp.p_L = p;
    scan.points.push_back(lp);
  }
  std::vector<LidarPoint> out = preprocess_scan(scan, cfg);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].p_L, Eigen::Vector3f(2, 0, 0));
  EXPECT_EQ(out[1].p_L, Eigen::Vector3f(0, 3, 0));
  EXPECT_EQ(out[2].p_L, Eigen::Vector3f(0, 0, 9.9f));
  cfg.point_stride = 2;  // indices 0, 2, 4: only (0, 3, 0) survives
  out = preprocess_scan(scan, cfg);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].p_L, Eigen::Vector3f(0, 3, 0));
}

TEST(Preprocess, KeepsThePointNearestTheVoxelCentre) {
  LidarConfig cfg;
  cfg.point_stride = 1;
  cfg.voxel_size = 1.0;
  cfg.blind = 0.0;
  LidarScan scan;
  for (const Eigen::Vector3f& p : {Eigen::Vector3f(5.9f, 0.1f, 0.1f), Eigen::Vector3f(5.4f, 0.6f, 0.5f),
                                   Eigen::Vector3f(7.5f, 0.5f, 0.5f), Eigen::Vector3f(5.5f, 0.5f, 0.9f)}) {
    LidarPoint lp;
    lp.p_L = p;
    lp.dt = p.x();
    scan.points.push_back(lp);
  }
  const std::vector<LidarPoint> out = preprocess_scan(scan, cfg);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].p_L, Eigen::Vector3f(5.4f, 0.6f, 0.5f));  // the first voxel's point nearest (5.5, 0.5, 0.5)
  EXPECT_EQ(out[0].dt, 5.4f);                                 // with its own time
  EXPECT_EQ(out[1].p_L, Eigen::Vector3f(7.5f, 0.5f, 0.5f));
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
