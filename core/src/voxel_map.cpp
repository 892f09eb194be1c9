#include "liuw/core/voxel_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "floor_int.hpp"

namespace liuw {
namespace {

constexpr size_t kInitialTableSize = size_t{1} << 14;

/// Squared distance written as Eigen's Vector3f::squaredNorm() sums it (a0 + (a1 + a2)), so that a vectorised
/// loop over a voxel gives bit-identical distances to (p - q).squaredNorm().
inline float dist2(float dx, float dy, float dz) { return dx * dx + (dy * dy + dz * dz); }

// Four lanes at a time (GCC/Clang vector extensions: SSE2 on x86-64, NEON on ARM; lane-wise IEEE operations, so
// each lane's distance is the scalar one bit for bit).
typedef float V4f __attribute__((vector_size(16)));
typedef int32_t V4i __attribute__((vector_size(16)));
inline V4f load4(const float* p) {
  V4f v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline V4f splat(float v) { return V4f{v, v, v, v}; }
inline bool any_lane(V4i m) {
  uint64_t w[2];
  std::memcpy(w, &m, sizeof w);
  return (w[0] | w[1]) != 0;
}
inline V4f dist2(V4f dx, V4f dy, V4f dz) { return dx * dx + (dy * dy + dz * dz); }

constexpr float kInf = std::numeric_limits<float>::infinity();

/// The 2x2x2 block of voxels covering [q - s/2, q + s/2] and the order to visit them in: nearest box first.
struct BlockVisit {
  int32_t base[3];  ///< the block's lowest voxel
  int order[8];     ///< visit order: each voxel's index in the (dx, dy, dz) order
  float box[8];     ///< per voxel index: squared distance from q to its box, less a rounding margin
};

inline BlockVisit plan_block_visit(const Eigen::Vector3f& q, float size, float inv_size) {
  BlockVisit v;
  for (int a = 0; a < 3; ++a) v.base[a] = static_cast<int32_t>(detail::floor_int(q[a] * inv_size - 0.5f));
  // Per axis, the gap from q to the voxel on either side of the block's middle boundary (one of the two is 0),
  // shrunk by a margin that covers float rounding (1 mm plus a few ulp of the coordinates): a voxel whose box is
  // farther than the current k-th distance cannot hold a neighbour, and is skipped.
  const float margin = 1e-3f + 4.0f * std::numeric_limits<float>::epsilon() * q.cwiseAbs().maxCoeff();
  float gap[3][2];
  for (int a = 0; a < 3; ++a) {
    const float b1 = static_cast<float>(v.base[a] + 1) * size;
    const float g0 = std::max(0.0f, q[a] - b1 - margin), g1 = std::max(0.0f, b1 - q[a] - margin);
    gap[a][0] = g0 * g0;
    gap[a][1] = g1 * g1;
  }
  // The visit order by box distance: per axis the near voxel (gap 0) and the far one (gap g); with the axes sorted
  // by g (g1 <= g2 <= g3) the boxes in increasing distance flip {}, {a1}, {a2}, then {a1,a2} and {a3} in the
  // order of g1 + g2 and g3, then {a1,a3}, {a2,a3}, {a1,a2,a3}.
  int near[3], ax[3] = {0, 1, 2};
  float far_gap[3];
  for (int a = 0; a < 3; ++a) {
    near[a] = gap[a][0] <= gap[a][1] ? 0 : 1;
    far_gap[a] = gap[a][1 - near[a]];
  }
  if (far_gap[ax[1]] < far_gap[ax[0]]) std::swap(ax[0], ax[1]);
  if (far_gap[ax[2]] < far_gap[ax[1]]) std::swap(ax[1], ax[2]);
  if (far_gap[ax[1]] < far_gap[ax[0]]) std::swap(ax[0], ax[1]);
  const int f1 = 1 << ax[0], f2 = 1 << ax[1], f3 = 1 << ax[2];  // axis a flips bit a
  const bool pair_first = far_gap[ax[0]] + far_gap[ax[1]] <= far_gap[ax[2]];
  const int flips[8] = {0, f1, f2, pair_first ? f1 | f2 : f3, pair_first ? f3 : f1 | f2, f1 | f3, f2 | f3, f1 | f2 | f3};
  for (int i = 0; i < 8; ++i) {
    const int d[3] = {near[0] ^ (flips[i] & 1), near[1] ^ ((flips[i] >> 1) & 1), near[2] ^ ((flips[i] >> 2) & 1)};
    v.order[i] = (d[0] << 2) | (d[1] << 1) | d[2];
    v.box[v.order[i]] = gap[0][d[0]] + gap[1][d[1]] + gap[2][d[2]];
  }
  return v;
}

/// Storage of the best-k list: up to kLocal entries on the stack, more on the heap.
struct BestKStorage {
  static constexpr int kLocal = 32;
  explicit BestKStorage(int k) {
    if (k <= kLocal) return;
    d2_heap.resize(static_cast<size_t>(k));
    rank_heap.resize(static_cast<size_t>(k));
    x_heap.resize(static_cast<size_t>(k));
    d2 = d2_heap.data();
    rank = rank_heap.data();
    x = x_heap.data();
  }
  BestKStorage(const BestKStorage&) = delete;  // points into its own arrays
  BestKStorage& operator=(const BestKStorage&) = delete;
  float d2_local[kLocal];
  uint32_t rank_local[kLocal];
  const float* x_local[kLocal];
  float* d2 = d2_local;
  uint32_t* rank = rank_local;
  const float** x = x_local;
  std::vector<float> d2_heap;
  std::vector<uint32_t> rank_heap;
  std::vector<const float*> x_heap;
};

/// Inserts a candidate (distance d2, rank, where its x is) into the list of the best n <= k so far, sorted by
/// (distance, rank), when it belongs among the best k. The list is passed as locals so that the caller's loop
/// keeps them in registers.
inline void offer_best(float d2, uint32_t rank, const float* x, int k, int& n, float* cd, uint32_t* cr,
                       const float** cp) {
  auto before = [&](int i) { return d2 < cd[i] || (d2 == cd[i] && rank < cr[i]); };
  if (n == k && !before(k - 1)) return;
  int i = (n < k) ? n++ : k - 1;
  while (i > 0 && before(i - 1)) {
    cd[i] = cd[i - 1];
    cr[i] = cr[i - 1];
    cp[i] = cp[i - 1];
    --i;
  }
  cd[i] = d2;
  cr[i] = rank;
  cp[i] = x;
}

int log2_of(size_t n) {
  int b = 0;
  while ((size_t{1} << b) < n) ++b;
  return b;
}

}  // namespace

VoxelMap::VoxelMap(const MapConfig& config)
    : cfg_(config),
      inv_size_(1.0f / static_cast<float>(config.voxel_size)),
      size_(static_cast<float>(config.voxel_size)),
      cap_(static_cast<size_t>(std::max(0, config.max_points_per_voxel))),
      stride_((cap_ + 3) / 4 * 4) {
  rehash(kInitialTableSize);
}

VoxelKey VoxelMap::key_of(const Eigen::Vector3f& p) const {
  return {static_cast<int32_t>(detail::floor_int(p.x() * inv_size_)),
          static_cast<int32_t>(detail::floor_int(p.y() * inv_size_)),
          static_cast<int32_t>(detail::floor_int(p.z() * inv_size_))};
}

inline size_t VoxelMap::home(const VoxelKey& k) const {
  const uint64_t h = (static_cast<uint64_t>(static_cast<uint32_t>(k.x)) * 73856093ULL) ^
                     (static_cast<uint64_t>(static_cast<uint32_t>(k.y)) * 19349669ULL) ^
                     (static_cast<uint64_t>(static_cast<uint32_t>(k.z)) * 83492791ULL);
  return static_cast<size_t>((h * 0x9E3779B97F4A7C15ULL) >> shift_);  // Fibonacci hashing: the high bits
}

inline uint32_t VoxelMap::find(const VoxelKey& k) const {
  for (size_t i = home(k);; i = (i + 1) & mask_) {
    const Entry& e = table_[i];
    if (e.slot == kNone) return kNone;
    if (e.key == k) return e.slot;
  }
}

uint32_t VoxelMap::find_or_add(const VoxelKey& k) {
  size_t i = home(k);
  for (;; i = (i + 1) & mask_) {
    const Entry& e = table_[i];
    if (e.slot == kNone) break;
    if (e.key == k) return e.slot;
  }
  if (2 * (num_voxels_ + 1) > table_.size()) {  // keep the table at most half full
    rehash(2 * table_.size());
    for (i = home(k); table_[i].slot != kNone; i = (i + 1) & mask_) {
    }
  }
  uint32_t slot;
  if (!free_slots_.empty()) {
    slot = free_slots_.back();
    free_slots_.pop_back();
    slot_key_[slot] = k;
    std::fill(xs(slot), xs(slot) + 3 * stride_, kInf);
  } else {
    slot = static_cast<uint32_t>(count_.size());
    count_.push_back(0);
    slot_key_.push_back(k);
    coords_.resize(coords_.size() + 3 * stride_, kInf);  // unused lanes are at infinity: never a neighbour
  }
  table_[i] = {k, slot};
  ++num_voxels_;
  return slot;
}

void VoxelMap::erase_entry(size_t i) {
  // Backward-shift deletion: move later entries of the probe run into the hole unless their home lies
  // cyclically in (hole, j], so that every key stays reachable from its home without tombstones.
  for (size_t j = i;;) {
    j = (j + 1) & mask_;
    if (table_[j].slot == kNone) break;
    const size_t h = home(table_[j].key);
    const bool stays = (i <= j) ? (i < h && h <= j) : (i < h || h <= j);
    if (stays) continue;
    table_[i] = table_[j];
    i = j;
  }
  table_[i].slot = kNone;
}

void VoxelMap::rehash(size_t table_size) {
  table_.assign(table_size, Entry{});
  mask_ = table_size - 1;
  shift_ = 64 - log2_of(table_size);
  for (uint32_t s = 0; s < count_.size(); ++s) {
    if (count_[s] == 0) continue;
    size_t i = home(slot_key_[s]);
    while (table_[i].slot != kNone) i = (i + 1) & mask_;
    table_[i] = {slot_key_[s], s};
  }
}

size_t VoxelMap::insert(const std::vector<Eigen::Vector3f>& points_G) {
  const float min_d2 = static_cast<float>(cfg_.min_point_distance * cfg_.min_point_distance);
  size_t n = 0;
  if (cap_ == 0) return 0;
  for (const auto& p : points_G) {
    if (!p.allFinite()) continue;
    const uint32_t slot = find_or_add(key_of(p));
    const uint32_t c = count_[slot];
    if (c >= cap_) continue;
    float* x = xs(slot);
    float* y = x + stride_;
    float* z = y + stride_;
    const V4f px = splat(p.x()), py = splat(p.y()), pz = splat(p.z()), lim = splat(min_d2);
    bool close = false;
    for (uint32_t j = 0; j < c && !close; j += 4)
      close = any_lane(dist2(load4(x + j) - px, load4(y + j) - py, load4(z + j) - pz) < lim);
    if (close) continue;
    x[c] = p.x();
    y[c] = p.y();
    z[c] = p.z();
    count_[slot] = c + 1;
    ++n;
  }
  num_points_ += n;
  return n;
}

int VoxelMap::knn(const Eigen::Vector3f& q, int k, float max_dist2, Eigen::Vector3f* out, float* out_d2) const {
  if (k <= 0) return 0;
  // The result is defined as the first k of all points within max_dist2, stably sorted by distance in the visit
  // order (dx, dy, dz; points in insertion order): ties go to the earlier point. Each candidate carries that
  // order as its rank, so the voxels can be visited nearest first (the list fills with near points at once and
  // prunes the rest) and the result is still exactly that.
  const BlockVisit v = plan_block_visit(q, size_, inv_size_);
  BestKStorage storage(k);
  float* cd = storage.d2;
  uint32_t* cr = storage.rank;
  const float** cp = storage.x;
  int n = 0;
  const V4f qx = splat(q.x()), qy = splat(q.y()), qz = splat(q.z());
  for (int oi = 0; oi < 8; ++oi) {
    const int o = v.order[oi];
    // Only a point with d2 <= bound can enter the list (d2 <= max_dist2 while it has fewer than k, then
    // (d2, rank) before the k-th's): a filter; the exact test is offer_best's.
    float bound = n < k ? max_dist2 : cd[k - 1];
    if (v.box[o] > bound) break;  // sorted: the remaining voxels are farther still
    const uint32_t slot = find({v.base[0] + (o >> 2), v.base[1] + ((o >> 1) & 1), v.base[2] + (o & 1)});
    if (slot == kNone) continue;
    const float* x = xs(slot);
    const float* y = x + stride_;
    const float* z = y + stride_;
    const uint32_t c = count_[slot];
    for (uint32_t g = 0; g < c; g += 4) {
      const V4f d = dist2(load4(x + g) - qx, load4(y + g) - qy, load4(z + g) - qz);
      if (!any_lane(d <= splat(bound))) continue;
      const uint32_t lanes = std::min<uint32_t>(4, c - g);
      for (uint32_t l = 0; l < lanes; ++l) {
        const float dl = d[l];
        if (dl > max_dist2) continue;
        offer_best(dl, (static_cast<uint32_t>(o) << 24) | (g + l), x + g + l, k, n, cd, cr, cp);
      }
      bound = n < k ? max_dist2 : cd[k - 1];
    }
  }
  for (int i = 0; i < n; ++i) {
    out_d2[i] = cd[i];
    out[i] = Eigen::Vector3f(cp[i][0], cp[i][stride_], cp[i][2 * stride_]);
  }
  return n;
}

size_t VoxelMap::remove_far(const Eigen::Vector3d& center, double radius) {
  const double r2 = radius * radius;
  const double s = cfg_.voxel_size;
  size_t removed = 0;
  for (size_t i = 0; i < table_.size();) {
    const Entry& e = table_[i];
    if (e.slot == kNone) {
      ++i;
      continue;
    }
    const Eigen::Vector3d c((e.key.x + 0.5) * s, (e.key.y + 0.5) * s, (e.key.z + 0.5) * s);
    if ((c - center).squaredNorm() <= r2) {
      ++i;
      continue;
    }
    num_points_ -= count_[e.slot];
    count_[e.slot] = 0;
    free_slots_.push_back(e.slot);
    --num_voxels_;
    ++removed;
    // The deletion shifts later entries of the probe run back, possibly into i: look at i again. Entries not yet
    // examined only move to indices >= i; an entry that wraps around from the table's start was examined (and
    // kept) already, so it is kept wherever it lands.
    erase_entry(i);
  }
  return removed;
}

std::vector<Eigen::Vector3f> VoxelMap::points() const {
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(num_points_);
  for (uint32_t s = 0; s < count_.size(); ++s) {
    const float* x = xs(s);
    for (uint32_t j = 0; j < count_[s]; ++j) pts.emplace_back(x[j], x[stride_ + j], x[2 * stride_ + j]);
  }
  return pts;
}

void VoxelMap::clear() {
  coords_.clear();
  count_.clear();
  slot_key_.clear();
  free_slots_.clear();
  num_points_ = num_voxels_ = 0;
  rehash(kInitialTableSize);
}

}  // namespace liuw
