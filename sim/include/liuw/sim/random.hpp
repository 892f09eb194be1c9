// Deterministic random streams: every sensor (and every LiDAR scan) draws from its own generator seeded from
// (scenario seed, stream, index), so results do not depend on the thread count or the order of generation.
#pragma once

#include <cstdint>
#include <random>

namespace liuw::sim {

enum class Stream : uint64_t { kImu = 1, kWheel = 2, kUwb = 3, kLidar = 4, kStart = 5, kWorld = 6 };

/// SplitMix64 finaliser of the three inputs.
inline uint64_t derive_seed(uint64_t seed, Stream stream, uint64_t index = 0) {
  uint64_t z = seed * 0x9E3779B97F4A7C15ULL + static_cast<uint64_t>(stream) * 0xBF58476D1CE4E5B9ULL +
               index * 0x94D049BB133111EBULL + 0x2545F4914F6CDD1DULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

using Rng = std::mt19937_64;

}  // namespace liuw::sim
