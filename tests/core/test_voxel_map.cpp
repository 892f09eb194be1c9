// The hashed voxel map against brute force: k nearest neighbours within half a voxel, insertion rules, and
// the bounded local map.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "liuw/core/voxel_map.hpp"

using namespace liuw;

TEST(VoxelMap, KnnMatchesBruteForceWithinHalfVoxel) {
  MapConfig cfg;
  cfg.voxel_size = 1.0;
  cfg.max_points_per_voxel = 1000;
  cfg.min_point_distance = 0.0;
  VoxelMap map(cfg);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-5.0f, 5.0f);
  std::vector<Eigen::Vector3f> pts(20000);
  for (auto& p : pts) p = Eigen::Vector3f(u(rng), u(rng), u(rng));
  ASSERT_EQ(map.insert(pts), pts.size());
  const int k = 5;
  const float max_d2 = 0.25f;  // (voxel / 2)^2: the exactness radius
  int checked = 0;
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector3f query(u(rng), u(rng), u(rng));
    std::vector<float> d2(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) d2[i] = (pts[i] - query).squaredNorm();
    std::vector<float> sorted = d2;
    std::partial_sort(sorted.begin(), sorted.begin() + k, sorted.end());
    Eigen::Vector3f nn[k];
    float nd2[k];
    const int found = map.knn(query, k, max_d2, nn, nd2);
    const int expect = static_cast<int>(std::count_if(sorted.begin(), sorted.begin() + k, [&](float d) { return d <= max_d2; }));
    ASSERT_EQ(found, expect);
    for (int i = 0; i < found; ++i) {
      EXPECT_FLOAT_EQ(nd2[i], sorted[static_cast<size_t>(i)]);
      EXPECT_FLOAT_EQ((nn[i] - query).squaredNorm(), nd2[i]);
    }
    checked += found;
  }
  EXPECT_GT(checked, 1000);
}

TEST(VoxelMap, InsertionRespectsMinDistanceAndCapacity) {
  MapConfig cfg;
  cfg.voxel_size = 1.0;
  cfg.max_points_per_voxel = 3;
  cfg.min_point_distance = 0.1;
  VoxelMap map(cfg);
  EXPECT_EQ(map.insert({{0.5f, 0.5f, 0.5f}, {0.52f, 0.5f, 0.5f}}), 1u);          // too close
  EXPECT_EQ(map.insert({{0.1f, 0.1f, 0.1f}, {0.9f, 0.9f, 0.9f}, {0.1f, 0.9f, 0.1f}}), 2u);  // capacity 3
  EXPECT_EQ(map.num_points(), 3u);
  EXPECT_EQ(map.num_voxels(), 1u);
}

TEST(VoxelMap, RemoveFarKeepsMapBounded) {
  MapConfig cfg;
  cfg.voxel_size = 1.0;
  VoxelMap map(cfg);
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 1000; ++i) line.emplace_back(static_cast<float>(i) + 0.5f, 0.5f, 0.5f);
  map.insert(line);
  EXPECT_EQ(map.num_voxels(), 1000u);
  map.remove_far(Eigen::Vector3d(500.5, 0.5, 0.5), 100.0);
  EXPECT_EQ(map.num_voxels(), 201u);
  EXPECT_EQ(map.num_points(), 201u);
  for (const auto& p : map.points()) EXPECT_LE(std::abs(p.x() - 500.5f), 100.0f);
}
