// liuw run's global map (apps/global_map.hpp) against the plain definition: one point per output_resolution cell,
// the first seen, in the order cells are first seen (an unordered_set of cell keys and a vector of points, as the
// map was kept before), written with io::write_pcd: the same map.pcd byte for byte.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <unordered_set>

#include "../io/temp_dir.hpp"
#include "global_map.hpp"
#include "liuw/io/writers.hpp"

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<Eigen::Vector3f> reference(const std::vector<std::vector<Eigen::Vector3f>>& scans, double res) {
  std::unordered_set<uint64_t> cells;
  std::vector<Eigen::Vector3f> out;
  for (const auto& scan : scans) {
    for (const auto& p : scan) {
      const int64_t kx = static_cast<int64_t>(std::floor(p.x() / res)), ky = static_cast<int64_t>(std::floor(p.y() / res)),
                    kz = static_cast<int64_t>(std::floor(p.z() / res));
      const uint64_t key = (static_cast<uint64_t>(kx & 0x1FFFFF) << 42) | (static_cast<uint64_t>(ky & 0x1FFFFF) << 21) |
                           static_cast<uint64_t>(kz & 0x1FFFFF);
      if (cells.insert(key).second) out.push_back(p);
    }
  }
  return out;
}

}  // namespace

TEST(GlobalMap, SameMapPcdAsOnePointPerCellFirstSeen) {
  liuw::test::TempDir dir;
  const double res = 0.25;  // exact in binary: p / res and p * (1 / res) agree
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> u(-30.0f, 30.0f), v(-2.0f, 2.0f);
  std::vector<std::vector<Eigen::Vector3f>> scans(40);
  for (size_t s = 0; s < scans.size(); ++s) {
    for (int i = 0; i < 3000; ++i) scans[s].emplace_back(u(rng) + 10.0f * s, v(rng), v(rng));  // revisits, negatives
  }
  // Cells 2^21 cells apart share a key (the key's 21 bits per axis): kept as one cell, as before.
  scans.push_back({Eigen::Vector3f(0.1f, 0.1f, 0.1f), Eigen::Vector3f(0.1f + 0.25f * (1 << 21), 0.1f, 0.1f)});
  liuw::apps::GlobalMap map(res, dir.file("map.pcd"));
  for (const auto& scan : scans) map.add(scan);
  const std::vector<Eigen::Vector3f> want = reference(scans, res);
  EXPECT_EQ(map.size(), want.size());
  map.save();
  liuw::io::write_pcd(dir.file("want.pcd"), want);
  EXPECT_EQ(slurp(dir.file("map.pcd")), slurp(dir.file("want.pcd")));
  EXPECT_LT(want.size(), 40u * 3000u);  // revisited cells were merged, or the test proves little

  liuw::apps::GlobalMap off(res, "");  // --no-map: nothing kept, nothing written
  off.add(scans[0]);
  off.save();
  EXPECT_EQ(off.size(), 0u);
}
