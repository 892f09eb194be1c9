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

namespace {

/// Brute-force k nearest (squared distances, ascending) within max_d2.
std::vector<float> brute_knn(const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3f& q, int k, float max_d2) {
  std::vector<float> d2;
  for (const auto& p : pts) {
    const float d = (p - q).squaredNorm();
    if (d <= max_d2) d2.push_back(d);
  }
  std::sort(d2.begin(), d2.end());
  if (d2.size() > static_cast<size_t>(k)) d2.resize(static_cast<size_t>(k));
  return d2;
}

}  // namespace

// Growth of the hash table (far more voxels than its initial size), erasing most of them (the table's deletion
// must keep every remaining voxel reachable), and re-filling the freed slots: the k-NN still matches brute force
// over the points that remain, and the distances are exactly (bit for bit) those of Vector3f::squaredNorm.
TEST(VoxelMap, KnnMatchesBruteForceAfterGrowthRemovalAndReuse) {
  MapConfig cfg;
  cfg.voxel_size = 0.5;
  cfg.max_points_per_voxel = 100;
  cfg.min_point_distance = 0.0;
  VoxelMap map(cfg);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-100.0f, 100.0f), v(-2.0f, 2.0f), w(0.01f, 0.49f);
  std::vector<Eigen::Vector3f> pts(60000);
  for (auto& p : pts) p = Eigen::Vector3f(u(rng), v(rng), v(rng));  // ~ 25,000 voxels of 0.5 m
  // Two full voxels (more points than the search handles in one chunk), next to each other.
  for (int i = 0; i < 150; ++i) pts.emplace_back(10.0f + w(rng) * (i % 2 ? 1.0f : -1.0f), w(rng), w(rng));
  const size_t inserted = map.insert(pts);
  ASSERT_EQ(inserted, map.num_points());
  ASSERT_EQ(inserted, pts.size());  // no voxel overflows, so removal alone decides what remains
  ASSERT_GT(map.num_voxels(), 20000u);
  const Eigen::Vector3d center(10.0, 0.0, 0.0);
  const double radius = 15.0;
  const size_t removed = map.remove_far(center, radius);
  EXPECT_GT(removed, 15000u);
  // What a voxel-wise removal keeps: points whose voxel centre is within the radius.
  auto kept_by_centre = [&](const Eigen::Vector3f& p) {
    const Eigen::Vector3d c((std::floor(p.x() / 0.5f) + 0.5) * 0.5, (std::floor(p.y() / 0.5f) + 0.5) * 0.5,
                            (std::floor(p.z() / 0.5f) + 0.5) * 0.5);
    return (c - center).norm() <= radius;
  };
  std::vector<Eigen::Vector3f> remaining = map.points();
  EXPECT_EQ(remaining.size(), map.num_points());
  EXPECT_EQ(static_cast<size_t>(std::count_if(pts.begin(), pts.end(), kept_by_centre)), remaining.size());
  // Re-fill: new points everywhere (some land in freed slots, some in surviving voxels).
  std::vector<Eigen::Vector3f> more(20000);
  for (auto& p : more) p = Eigen::Vector3f(u(rng), v(rng), v(rng));
  map.insert(more);
  remaining = map.points();
  EXPECT_EQ(remaining.size(), map.num_points());
  const int k = 5;
  const float max_d2 = 0.0625f;  // (voxel / 2)^2
  int checked = 0;
  for (int q = 0; q < 2100; ++q) {
    const Eigen::Vector3f query = q < 2000 ? Eigen::Vector3f(u(rng), v(rng), v(rng))
                                           : Eigen::Vector3f(10.0f + 0.3f * (w(rng) - 0.25f), w(rng), w(rng));
    const std::vector<float> want = brute_knn(remaining, query, k, max_d2);
    Eigen::Vector3f nn[k];
    float nd2[k];
    const int found = map.knn(query, k, max_d2, nn, nd2);
    ASSERT_EQ(found, static_cast<int>(want.size())) << "query " << q;
    for (int i = 0; i < found; ++i) {
      EXPECT_EQ(nd2[i], want[static_cast<size_t>(i)]);
      EXPECT_EQ(nd2[i], (nn[i] - query).squaredNorm());
    }
    checked += found;
  }
  EXPECT_GT(checked, 700);
  map.clear();
  EXPECT_EQ(map.num_points(), 0u);
  EXPECT_EQ(map.num_voxels(), 0u);
  Eigen::Vector3f nn[k];
  float nd2[k];
  EXPECT_EQ(map.knn(Eigen::Vector3f::Zero(), k, 1.0f, nn, nd2), 0);
}
