// The local map's k-NN and insertion (core/include/liuw/core/voxel_map.hpp) against three baselines at
// realistic sizes: a 100k-point map (a 270 m stretch of roadway at the map's density of about 20 points per
// square metre) and 5,000 queries on its surfaces (one downsampled scan), k = 5 within 1.5 m:
//   - brute force (every map point per query),
//   - a sorted baseline (points sorted along the tunnel axis, a +-1.5 m window per query),
//   - a static k-d tree (the structure ikd-Tree makes incremental; its build stands in for a rebuild).
// The exactness of the voxel search (it only looks at the 2x2x2 voxels around the query) is reported as
// the fraction of queries whose k distances equal the exact ones.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "bench_scene.hpp"
#include "liuw/core/voxel_map.hpp"

namespace liuw::bench {
namespace {

constexpr int kK = 5;
constexpr float kMaxDist2 = 1.5f * 1.5f;

/// The best k of a query (sorted by distance): the insertion step every search below shares.
struct TopK {
  float d2[kK];
  int idx[kK];
  int n = 0;
  void push(float d, int i) {
    if (d > kMaxDist2 || (n == kK && d >= d2[kK - 1])) return;
    int j = (n < kK) ? n++ : kK - 1;
    while (j > 0 && d2[j - 1] > d) {
      d2[j] = d2[j - 1];
      idx[j] = idx[j - 1];
      --j;
    }
    d2[j] = d;
    idx[j] = i;
  }
  float worst() const { return n == kK ? d2[kK - 1] : kMaxDist2; }
};

/// A static k-d tree over points (median split on the widest axis, leaves of 16 points).
class KdTree {
 public:
  explicit KdTree(const std::vector<Eigen::Vector3f>& pts) : pts_(pts), order_(pts.size()) {
    std::iota(order_.begin(), order_.end(), 0);
    nodes_.reserve(2 * pts.size() / kLeaf + 2);
    build(0, static_cast<int>(pts.size()));
  }
  void knn(const Eigen::Vector3f& q, TopK& top) const { search(0, q, top); }

 private:
  static constexpr int kLeaf = 16;
  struct Node {
    int begin = 0, end = 0, axis = -1, left = -1, right = -1;
    float split = 0.0f;
  };
  int build(int b, int e) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({b, e, -1, -1, -1, 0.0f});
    if (e - b <= kLeaf) return id;
    Eigen::Vector3f lo = pts_[static_cast<size_t>(order_[static_cast<size_t>(b)])], hi = lo;
    for (int i = b; i < e; ++i) {
      lo = lo.cwiseMin(pts_[static_cast<size_t>(order_[static_cast<size_t>(i)])]);
      hi = hi.cwiseMax(pts_[static_cast<size_t>(order_[static_cast<size_t>(i)])]);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    const int mid = (b + e) / 2;
    std::nth_element(order_.begin() + b, order_.begin() + mid, order_.begin() + e, [&](int i, int j) {
      return pts_[static_cast<size_t>(i)][axis] < pts_[static_cast<size_t>(j)][axis];
    });
    const float split = pts_[static_cast<size_t>(order_[static_cast<size_t>(mid)])][axis];
    const int l = build(b, mid), r = build(mid, e);
    Node& nd = nodes_[static_cast<size_t>(id)];
    nd.axis = axis;
    nd.split = split;
    nd.left = l;
    nd.right = r;
    return id;
  }
  void search(int id, const Eigen::Vector3f& q, TopK& top) const {
    const Node& nd = nodes_[static_cast<size_t>(id)];
    if (nd.axis < 0) {
      for (int i = nd.begin; i < nd.end; ++i) {
        const int k = order_[static_cast<size_t>(i)];
        top.push((pts_[static_cast<size_t>(k)] - q).squaredNorm(), k);
      }
      return;
    }
    const float diff = q[nd.axis] - nd.split;
    search(diff < 0 ? nd.left : nd.right, q, top);
    if (diff * diff < top.worst()) search(diff < 0 ? nd.right : nd.left, q, top);
  }
  const std::vector<Eigen::Vector3f>& pts_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

/// Points sorted along x (the tunnel axis) and searched in an x window.
struct SortedX {
  explicit SortedX(std::vector<Eigen::Vector3f> p) : pts(std::move(p)) {
    std::sort(pts.begin(), pts.end(), [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return a.x() < b.x(); });
  }
  void knn(const Eigen::Vector3f& q, TopK& top) const {
    const float r = std::sqrt(kMaxDist2);
    auto it = std::lower_bound(pts.begin(), pts.end(), q.x() - r,
                               [](const Eigen::Vector3f& a, float x) { return a.x() < x; });
    for (; it != pts.end() && it->x() <= q.x() + r; ++it)
      top.push((*it - q).squaredNorm(), static_cast<int>(it - pts.begin()));
  }
  std::vector<Eigen::Vector3f> pts;
};

struct MapScene {
  std::vector<Eigen::Vector3f> raw;      // what is inserted (jittered grid at 0.22 m)
  VoxelMap map{MapConfig{}};
  std::vector<Eigen::Vector3f> stored;   // the map's points: the baselines search these
  std::vector<Eigen::Vector3f> queries;  // 5,000 points on the surfaces, 2 cm noise
  std::vector<Eigen::Vector3f> scan;     // 5,000 new points for an insertion into the full map
};

const MapScene& map_scene() {
  static const MapScene s = [] {
    MapScene ms;
    Tunnel tn;
    tn.length = 270.0;
    std::mt19937 rng(5);
    ms.raw = surface_points(tn, 0.22, rng);
    ms.map.insert(ms.raw);
    ms.stored = ms.map.points();
    std::vector<Eigen::Vector3f> other = surface_points(tn, 0.22, rng);
    std::normal_distribution<float> noise(0.0f, 0.02f);
    for (size_t i : random_subset(other.size(), 5000, rng)) {
      const Eigen::Vector3f p = other[i] + Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
      ms.queries.push_back(p);
    }
    for (size_t i : random_subset(other.size(), 5000, rng)) ms.scan.push_back(other[i]);
    return ms;
  }();
  return s;
}

void set_query_counters(benchmark::State& st, const MapScene& ms) {
  st.counters["map_points"] = static_cast<double>(ms.stored.size());
  st.counters["queries"] = static_cast<double>(ms.queries.size());
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(ms.queries.size()));
}

void BM_VoxelMap_Knn(benchmark::State& st) {
  const MapScene& ms = map_scene();
  Eigen::Vector3f nn[kK];
  float d2[kK];
  for (auto _ : st) {
    int found = 0;
    for (const auto& q : ms.queries) found += ms.map.knn(q, kK, kMaxDist2, nn, d2);
    benchmark::DoNotOptimize(found);
  }
  // Exactness against the exact (sorted) search, outside the timing.
  const SortedX exact(ms.stored);
  int same = 0;
  for (const auto& q : ms.queries) {
    TopK top;
    exact.knn(q, top);
    const int n = ms.map.knn(q, kK, kMaxDist2, nn, d2);
    bool eq = n == top.n;
    for (int i = 0; eq && i < n; ++i) eq = std::abs(d2[i] - top.d2[i]) < 1e-6f;
    same += eq ? 1 : 0;
  }
  st.counters["exact_frac"] = static_cast<double>(same) / static_cast<double>(ms.queries.size());
  set_query_counters(st, ms);
}
BENCHMARK(BM_VoxelMap_Knn)->Unit(benchmark::kMillisecond);

void BM_BruteForce_Knn(benchmark::State& st) {
  const MapScene& ms = map_scene();
  for (auto _ : st) {
    int found = 0;
    for (const auto& q : ms.queries) {
      TopK top;
      for (size_t i = 0; i < ms.stored.size(); ++i) top.push((ms.stored[i] - q).squaredNorm(), static_cast<int>(i));
      found += top.n;
    }
    benchmark::DoNotOptimize(found);
  }
  set_query_counters(st, ms);
}
BENCHMARK(BM_BruteForce_Knn)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_SortedX_Knn(benchmark::State& st) {
  const MapScene& ms = map_scene();
  const SortedX sorted(ms.stored);
  for (auto _ : st) {
    int found = 0;
    for (const auto& q : ms.queries) {
      TopK top;
      sorted.knn(q, top);
      found += top.n;
    }
    benchmark::DoNotOptimize(found);
  }
  set_query_counters(st, ms);
}
BENCHMARK(BM_SortedX_Knn)->Unit(benchmark::kMillisecond);

void BM_KdTree_Knn(benchmark::State& st) {
  const MapScene& ms = map_scene();
  const KdTree tree(ms.stored);
  for (auto _ : st) {
    int found = 0;
    for (const auto& q : ms.queries) {
      TopK top;
      tree.knn(q, top);
      found += top.n;
    }
    benchmark::DoNotOptimize(found);
  }
  set_query_counters(st, ms);
}
BENCHMARK(BM_KdTree_Knn)->Unit(benchmark::kMillisecond);

/// Building the whole 100k map from scratch: VoxelMap insertion vs a k-d tree build.
void BM_VoxelMap_InsertAll(benchmark::State& st) {
  const MapScene& ms = map_scene();
  size_t inserted = 0;
  for (auto _ : st) {
    VoxelMap map{MapConfig{}};
    inserted = map.insert(ms.raw);
    benchmark::DoNotOptimize(inserted);
  }
  st.counters["points_in"] = static_cast<double>(ms.raw.size());
  st.counters["inserted"] = static_cast<double>(inserted);
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(ms.raw.size()));
}
BENCHMARK(BM_VoxelMap_InsertAll)->Unit(benchmark::kMillisecond);

void BM_KdTree_Build(benchmark::State& st) {
  const MapScene& ms = map_scene();
  for (auto _ : st) {
    const KdTree tree(ms.stored);
    benchmark::DoNotOptimize(&tree);
  }
  st.counters["points_in"] = static_cast<double>(ms.stored.size());
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(ms.stored.size()));
}
BENCHMARK(BM_KdTree_Build)->Unit(benchmark::kMillisecond);

/// The per-scan operation: 5,000 scan points into the full 100k map (most fall near stored points or in full
/// voxels and are rejected, as in steady-state mapping). The map copy is outside the timing.
void BM_VoxelMap_InsertScan(benchmark::State& st) {
  const MapScene& ms = map_scene();
  size_t inserted = 0;
  for (auto _ : st) {
    st.PauseTiming();
    VoxelMap map = ms.map;
    st.ResumeTiming();
    inserted = map.insert(ms.scan);
    benchmark::DoNotOptimize(inserted);
    st.PauseTiming();
    {
      VoxelMap gone = std::move(map);  // destruction outside the timing
    }
    st.ResumeTiming();
  }
  st.counters["points_in"] = static_cast<double>(ms.scan.size());
  st.counters["inserted"] = static_cast<double>(inserted);
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(ms.scan.size()));
}
BENCHMARK(BM_VoxelMap_InsertScan)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace liuw::bench
