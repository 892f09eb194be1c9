// The local map's k-NN and insertion (core/include/liuw/core/voxel_map.hpp) against baselines at realistic
// sizes: a 100k-point map (a 270 m stretch of roadway at the map's density of about 20 points per square metre)
// and 5,000 queries on its surfaces (one downsampled scan), k = 5 within 1.5 m:
//   - brute force (every map point per query),
//   - a sorted baseline (points sorted along the tunnel axis, a +-1.5 m window per query),
//   - a static k-d tree (the structure ikd-Tree makes incremental; its build stands in for a rebuild),
//   - the previous layout of VoxelMap (an unordered_map of std::vector per voxel, the same 2x2x2 search),
//   - iVox-like neighbourhoods (Faster-LIO): 0.5 m voxels, the query's voxel and its 6 face neighbours (NEARBY7),
//     also the 12 edge neighbours (NEARBY19), or all 26 (NEARBY27), in the same flat layout as VoxelMap.
// The exactness of each voxel search is reported as the fraction of queries whose k distances equal the exact
// ones (brute force over that structure's own points).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <unordered_map>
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

/// VoxelMap as it was before the flat layout (commit 61fb0e4): an unordered_map from the voxel key to a
/// std::vector of its points, the same insertion rules and the same 2x2x2 search.
class HashedVectorsMap {
 public:
  explicit HashedVectorsMap(const MapConfig& c) : cfg_(c), inv_(1.0f / static_cast<float>(c.voxel_size)) {
    voxels_.reserve(1 << 16);
  }
  size_t insert(const std::vector<Eigen::Vector3f>& pts) {
    const float min_d2 = static_cast<float>(cfg_.min_point_distance * cfg_.min_point_distance);
    const size_t cap = static_cast<size_t>(cfg_.max_points_per_voxel);
    size_t n = 0;
    for (const auto& p : pts) {
      auto& vox = voxels_[key_of(p)];
      if (vox.size() >= cap) continue;
      bool close = false;
      for (const auto& s : vox) close = close || (s - p).squaredNorm() < min_d2;
      if (close) continue;
      if (vox.empty()) vox.reserve(cap);
      vox.push_back(p);
      ++n;
    }
    return n;
  }
  void knn(const Eigen::Vector3f& q, TopK& top) const {
    const int32_t bx = static_cast<int32_t>(std::floor(q.x() * inv_ - 0.5f));
    const int32_t by = static_cast<int32_t>(std::floor(q.y() * inv_ - 0.5f));
    const int32_t bz = static_cast<int32_t>(std::floor(q.z() * inv_ - 0.5f));
    for (int32_t dx = 0; dx < 2; ++dx)
      for (int32_t dy = 0; dy < 2; ++dy)
        for (int32_t dz = 0; dz < 2; ++dz) {
          const auto it = voxels_.find({bx + dx, by + dy, bz + dz});
          if (it == voxels_.end()) continue;
          for (const auto& p : it->second) top.push((p - q).squaredNorm(), 0);
        }
  }

 private:
  struct KeyHash {
    size_t operator()(const VoxelKey& k) const {
      return static_cast<size_t>((static_cast<uint64_t>(static_cast<uint32_t>(k.x)) * 73856093ULL) ^
                                 (static_cast<uint64_t>(static_cast<uint32_t>(k.y)) * 19349669ULL) ^
                                 (static_cast<uint64_t>(static_cast<uint32_t>(k.z)) * 83492791ULL));
    }
  };
  VoxelKey key_of(const Eigen::Vector3f& p) const {
    return {static_cast<int32_t>(std::floor(p.x() * inv_)), static_cast<int32_t>(std::floor(p.y() * inv_)),
            static_cast<int32_t>(std::floor(p.z() * inv_))};
  }
  MapConfig cfg_;
  float inv_;
  std::unordered_map<VoxelKey, std::vector<Eigen::Vector3f>, KeyHash> voxels_;
};

/// iVox-like search (Faster-LIO): the voxels of a fixed neighbourhood of the query's own voxel. Flat layout as
/// VoxelMap (an open-addressing table to a slot; a slot's points contiguous as x[], y[], z[]), so that the
/// comparison is about the neighbourhood, not the container. Exact only for neighbours within the distance from
/// the query to the neighbourhood's boundary.
class NearbyMap {
 public:
  /// nearby: 7 (face neighbours), 19 (+ edges) or 27 (+ corners).
  NearbyMap(const MapConfig& c, int nearby) : cfg_(c), inv_(1.0f / static_cast<float>(c.voxel_size)) {
    cap_ = static_cast<size_t>(c.max_points_per_voxel);
    table_.assign(size_t{1} << 18, Entry{});
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const int l1 = std::abs(dx) + std::abs(dy) + std::abs(dz);
          if (l1 <= 1 || (nearby >= 19 && l1 == 2) || nearby >= 27) offsets_.push_back({dx, dy, dz});
        }
  }
  size_t insert(const std::vector<Eigen::Vector3f>& pts) {
    const float min_d2 = static_cast<float>(cfg_.min_point_distance * cfg_.min_point_distance);
    size_t n = 0;
    for (const auto& p : pts) {
      const uint32_t s = slot_of(key_of(p), true);
      const uint32_t c = count_[s];
      if (c >= cap_) continue;
      float* x = &coords_[s * 3 * cap_];
      bool close = false;
      for (uint32_t j = 0; j < c; ++j) {
        const Eigen::Vector3f d(x[j] - p.x(), x[cap_ + j] - p.y(), x[2 * cap_ + j] - p.z());
        close = close || d.squaredNorm() < min_d2;
      }
      if (close) continue;
      x[c] = p.x();
      x[cap_ + c] = p.y();
      x[2 * cap_ + c] = p.z();
      ++count_[s];
      ++n;
    }
    return n;
  }
  void knn(const Eigen::Vector3f& q, TopK& top) const {
    const VoxelKey k = key_of(q);
    for (const VoxelKey& o : offsets_) {
      const uint32_t s = const_cast<NearbyMap*>(this)->slot_of({k.x + o.x, k.y + o.y, k.z + o.z}, false);
      if (s == kNone) continue;
      const float* x = &coords_[s * 3 * cap_];
      float d2[64];
      const uint32_t c = count_[s];
      for (uint32_t j = 0; j < c; ++j) {
        const float dx = x[j] - q.x(), dy = x[cap_ + j] - q.y(), dz = x[2 * cap_ + j] - q.z();
        d2[j] = dx * dx + (dy * dy + dz * dz);
      }
      for (uint32_t j = 0; j < c; ++j) top.push(d2[j], 0);
    }
  }
  std::vector<Eigen::Vector3f> points() const {
    std::vector<Eigen::Vector3f> out;
    for (size_t s = 0; s < count_.size(); ++s)
      for (uint32_t j = 0; j < count_[s]; ++j)
        out.emplace_back(coords_[s * 3 * cap_ + j], coords_[s * 3 * cap_ + cap_ + j], coords_[s * 3 * cap_ + 2 * cap_ + j]);
    return out;
  }

 private:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;
  struct Entry {
    VoxelKey key;
    uint32_t slot = kNone;
  };
  VoxelKey key_of(const Eigen::Vector3f& p) const {
    return {static_cast<int32_t>(std::floor(p.x() * inv_)), static_cast<int32_t>(std::floor(p.y() * inv_)),
            static_cast<int32_t>(std::floor(p.z() * inv_))};
  }
  uint32_t slot_of(const VoxelKey& k, bool add) {
    const uint64_t h = (static_cast<uint64_t>(static_cast<uint32_t>(k.x)) * 73856093ULL) ^
                       (static_cast<uint64_t>(static_cast<uint32_t>(k.y)) * 19349669ULL) ^
                       (static_cast<uint64_t>(static_cast<uint32_t>(k.z)) * 83492791ULL);
    const size_t mask = table_.size() - 1;
    for (size_t i = static_cast<size_t>((h * 0x9E3779B97F4A7C15ULL) >> 46);; i = (i + 1) & mask) {
      if (table_[i].slot == kNone) {
        if (!add) return kNone;
        table_[i] = {k, static_cast<uint32_t>(count_.size())};
        count_.push_back(0);
        coords_.resize(coords_.size() + 3 * cap_);
        return table_[i].slot;
      }
      if (table_[i].key == k) return table_[i].slot;
    }
  }
  MapConfig cfg_;
  float inv_;
  size_t cap_ = 0;
  std::vector<VoxelKey> offsets_;
  std::vector<Entry> table_;  // 2^18 entries: at most half full for these scenes
  std::vector<uint32_t> count_;
  std::vector<float> coords_;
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

/// The fraction of queries whose k distances from `search` equal the exact ones over `stored`.
template <class Search>
double exact_fraction(const std::vector<Eigen::Vector3f>& stored, const std::vector<Eigen::Vector3f>& queries,
                      Search search) {
  const SortedX exact(stored);
  int same = 0;
  for (const auto& q : queries) {
    TopK want, got;
    exact.knn(q, want);
    search(q, got);
    bool eq = got.n == want.n;
    for (int i = 0; eq && i < got.n; ++i) eq = std::abs(got.d2[i] - want.d2[i]) < 1e-6f;
    same += eq ? 1 : 0;
  }
  return static_cast<double>(same) / static_cast<double>(queries.size());
}

/// The previous VoxelMap layout (unordered_map of vectors), same points, same 2x2x2 search.
void BM_HashedVectors_Knn(benchmark::State& st) {
  const MapScene& ms = map_scene();
  HashedVectorsMap map{MapConfig{}};
  map.insert(ms.raw);
  for (auto _ : st) {
    int found = 0;
    for (const auto& q : ms.queries) {
      TopK top;
      map.knn(q, top);
      found += top.n;
    }
    benchmark::DoNotOptimize(found);
  }
  st.counters["exact_frac"] =
      exact_fraction(ms.stored, ms.queries, [&](const Eigen::Vector3f& q, TopK& top) { map.knn(q, top); });
  set_query_counters(st, ms);
}
BENCHMARK(BM_HashedVectors_Knn)->Unit(benchmark::kMillisecond);

/// iVox-like NEARBY7 / 19 / 27 on 0.5 m voxels (range(0) = the neighbourhood size).
void BM_Nearby_Knn(benchmark::State& st) {
  const MapScene& ms = map_scene();
  MapConfig cfg;
  cfg.voxel_size = 0.5;
  NearbyMap map(cfg, static_cast<int>(st.range(0)));
  map.insert(ms.raw);
  const std::vector<Eigen::Vector3f> stored = map.points();
  for (auto _ : st) {
    int found = 0;
    for (const auto& q : ms.queries) {
      TopK top;
      map.knn(q, top);
      found += top.n;
    }
    benchmark::DoNotOptimize(found);
  }
  st.counters["exact_frac"] =
      exact_fraction(stored, ms.queries, [&](const Eigen::Vector3f& q, TopK& top) { map.knn(q, top); });
  st.counters["map_points"] = static_cast<double>(stored.size());
  st.counters["queries"] = static_cast<double>(ms.queries.size());
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(ms.queries.size()));
}
BENCHMARK(BM_Nearby_Knn)->ArgName("nearby")->Arg(7)->Arg(19)->Arg(27)->Unit(benchmark::kMillisecond);

/// Building the whole 100k map from scratch: VoxelMap insertion (and its previous layout) vs a k-d tree build.
template <class Map>
void BM_InsertAll(benchmark::State& st) {
  const MapScene& ms = map_scene();
  size_t inserted = 0;
  for (auto _ : st) {
    Map map{MapConfig{}};
    inserted = map.insert(ms.raw);
    benchmark::DoNotOptimize(inserted);
  }
  st.counters["points_in"] = static_cast<double>(ms.raw.size());
  st.counters["inserted"] = static_cast<double>(inserted);
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(ms.raw.size()));
}
BENCHMARK_TEMPLATE(BM_InsertAll, VoxelMap)->Name("BM_VoxelMap_InsertAll")->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_InsertAll, HashedVectorsMap)->Name("BM_HashedVectors_InsertAll")->Unit(benchmark::kMillisecond);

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
