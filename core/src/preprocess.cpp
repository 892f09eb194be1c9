#include "liuw/core/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "floor_int.hpp"
#include "liuw/core/parallel.hpp"

namespace liuw {
namespace {

/// The voxel cells of one scan: an open-addressing table (linear probing, at most half full) from a cell key to
/// the index of its kept point, kept per thread across scans. Entries of earlier scans are told apart by a
/// generation number, so that a new scan needs no clearing; the table grows (never shrinks) to the largest scan's
/// cell count.
class CellTable {
 public:
  void begin() {
    if (entries_.empty()) resize(4096);
    used_ = 0;
    if (++gen_ == 0) {  // wrapped: clear once every 2^32 scans
      std::fill(entries_.begin(), entries_.end(), Entry{});
      gen_ = 1;
    }
  }
  /// The index stored for key; `fresh` tells whether the key was just added (then the caller sets the index).
  uint32_t& find_or_add(uint64_t key, bool& fresh) {
    for (size_t i = slot_of(key);; i = (i + 1) & mask_) {
      Entry& e = entries_[i];
      if (e.gen != gen_) {
        if (2 * (used_ + 1) > entries_.size()) {
          grow();
          return find_or_add(key, fresh);
        }
        e = {key, 0, gen_};
        ++used_;
        fresh = true;
        return e.index;
      }
      if (e.key == key) {
        fresh = false;
        return e.index;
      }
    }
  }

 private:
  struct Entry {
    uint64_t key = 0;
    uint32_t index = 0;
    uint32_t gen = 0;
  };
  size_t slot_of(uint64_t key) const { return static_cast<size_t>((key * 0x9E3779B97F4A7C15ULL) >> shift_); }
  void resize(size_t n) {
    entries_.assign(n, Entry{});
    mask_ = n - 1;
    shift_ = 64;
    for (size_t s = n; s > 1; s >>= 1) --shift_;
  }
  void grow() {
    std::vector<Entry> old;
    old.swap(entries_);
    resize(2 * old.size());
    for (const Entry& e : old) {
      if (e.gen != gen_) continue;
      size_t i = slot_of(e.key);
      while (entries_[i].gen == gen_) i = (i + 1) & mask_;
      entries_[i] = e;
    }
  }
  std::vector<Entry> entries_;
  size_t mask_ = 0, used_ = 0;
  int shift_ = 64;
  uint32_t gen_ = 0;
};

/// The calling thread's cell table and per-cell distances, reused across scans. Reached through a function that
/// is not inlined, so that the loop holds a plain pointer (a thread_local in a shared library costs a
/// __tls_get_addr call per access otherwise).
struct Workspace {
  CellTable cells;
  std::vector<float> best_d2;
  std::vector<uint64_t> keys;  ///< with threads: each candidate's key
  std::vector<float> dist;     ///< and its distance to the voxel centre
};
[[gnu::noinline]] Workspace& workspace() {
  static thread_local Workspace ws;
  return ws;
}

/// lidar.blind <= range <= lidar.max_range (squared, in float as the points are).
struct RangeGate {
  explicit RangeGate(const LidarConfig& cfg)
      : blind2(static_cast<float>(cfg.blind * cfg.blind)), max2(static_cast<float>(cfg.max_range * cfg.max_range)) {}
  bool keeps(const LidarPoint& pt) const {
    const float r2 = pt.p_L.squaredNorm();
    return r2 >= blind2 && r2 <= max2;  // false for NaN
  }
  float blind2, max2;
};

/// The voxel key of a point and its squared distance to the voxel centre (in voxel units).
struct VoxelKeyer {
  VoxelKeyer(const RangeGate& gate, float inv_voxel) : range(gate), inv(inv_voxel) {}
  /// False when the point is out of range (also NaN).
  bool key_of(const LidarPoint& pt, uint64_t& key, float& d) const {
    if (!range.keeps(pt)) return false;
    const Eigen::Vector3f f = pt.p_L * inv;
    const int64_t kx = detail::floor_int(f.x()), ky = detail::floor_int(f.y()), kz = detail::floor_int(f.z());
    key = (static_cast<uint64_t>(kx & 0x1FFFFF) << 42) | (static_cast<uint64_t>(ky & 0x1FFFFF) << 21) |
          static_cast<uint64_t>(kz & 0x1FFFFF);
    const Eigen::Vector3f c(static_cast<float>(kx) + 0.5f, static_cast<float>(ky) + 0.5f, static_cast<float>(kz) + 0.5f);
    d = (f - c).squaredNorm();
    return true;
  }
  RangeGate range;
  float inv;
};

}  // namespace

void preprocess_scan(const LidarScan& scan, const LidarConfig& cfg, std::vector<LidarPoint>& out, int threads) {
  const RangeGate range(cfg);
  const size_t stride = static_cast<size_t>(std::max(1, cfg.point_stride));
  out.clear();
  const size_t candidates = (scan.points.size() + stride - 1) / stride;
  if (!(cfg.voxel_size > 0.0)) {
    out.reserve(candidates);
    for (size_t i = 0; i < scan.points.size(); i += stride)
      if (range.keeps(scan.points[i])) out.push_back(scan.points[i]);  // also drops NaN
    return;
  }
  const VoxelKeyer keyer(range, static_cast<float>(1.0 / cfg.voxel_size));
  // key -> index in out; the kept point is the one nearest the voxel centre (best_d2: its distance).
  Workspace& ws = workspace();
  CellTable& cells = ws.cells;
  std::vector<float>& best_d2 = ws.best_d2;
  cells.begin();
  best_d2.clear();
  auto select = [&](const LidarPoint& pt, uint64_t key, float d) {
    bool fresh = false;
    uint32_t& index = cells.find_or_add(key, fresh);
    if (fresh) {
      index = static_cast<uint32_t>(out.size());
      out.push_back(pt);
      best_d2.push_back(d);
    } else if (best_d2[index] > d) {
      out[index] = pt;
      best_d2[index] = d;
    }
  };
  if (threads == 1 || candidates < kParallelMinItems) {
    for (size_t i = 0; i < scan.points.size(); i += stride) {
      uint64_t key;
      float d;
      if (keyer.key_of(scan.points[i], key, d)) select(scan.points[i], key, d);
    }
    return;
  }
  // Keys and distances on the threads, then the same selection in point order.
  constexpr uint64_t kOut = ~uint64_t{0};  // never a key (keys have 63 bits)
  ws.keys.resize(candidates);
  ws.dist.resize(candidates);
  parallel_for(candidates, threads, [&](size_t c) {
    if (!keyer.key_of(scan.points[c * stride], ws.keys[c], ws.dist[c])) ws.keys[c] = kOut;
  });
  for (size_t c = 0; c < candidates; ++c)
    if (ws.keys[c] != kOut) select(scan.points[c * stride], ws.keys[c], ws.dist[c]);
}

std::vector<LidarPoint> preprocess_scan(const LidarScan& scan, const LidarConfig& cfg) {
  std::vector<LidarPoint> out;
  preprocess_scan(scan, cfg, out);
  return out;
}

}  // namespace liuw
