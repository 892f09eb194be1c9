#include "global_map.hpp"

#include <cmath>

namespace liuw::apps {

GlobalMap::GlobalMap(double resolution, const std::string& path) : inv_(1.0 / resolution) {
  if (!path.empty()) out_ = std::make_unique<io::PcdStreamWriter>(path);
}

void GlobalMap::add(const std::vector<Eigen::Vector3f>& pts) {
  if (!out_) return;
  for (const auto& p : pts) {
    // Cell coordinates on 21 bits each (as the map has always keyed them), then the 8x8x8 block and the bit.
    const uint64_t kx = static_cast<uint64_t>(static_cast<int64_t>(std::floor(p.x() * inv_))) & 0x1FFFFF;
    const uint64_t ky = static_cast<uint64_t>(static_cast<int64_t>(std::floor(p.y() * inv_))) & 0x1FFFFF;
    const uint64_t kz = static_cast<uint64_t>(static_cast<int64_t>(std::floor(p.z() * inv_))) & 0x1FFFFF;
    const uint64_t block = ((kx >> 3) << 36) | ((ky >> 3) << 18) | (kz >> 3);
    const unsigned bit = static_cast<unsigned>((kx & 7) | ((ky & 7) << 3) | ((kz & 7) << 6));
    uint64_t& word = blocks_[block][bit >> 6];
    const uint64_t mask = uint64_t{1} << (bit & 63);
    if (word & mask) continue;
    word |= mask;
    out_->add(p);
  }
}

void GlobalMap::save() {
  if (out_) out_->save();
}

}  // namespace liuw::apps
