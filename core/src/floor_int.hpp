// floor(v) as an integer without a libm call: on x86-64 without SSE4.1 (the baseline this builds for),
// std::floor(float) is an 18-instruction emulation, and the voxel keys of preprocessing and of the map take three
// per point. Equal to static_cast<int64_t>(std::floor(v)) for every finite v with |v| < 2^63.
#pragma once

#include <cstdint>

namespace liuw::detail {

inline int64_t floor_int(float v) {
  const int64_t i = static_cast<int64_t>(v);  // truncates toward zero
  return i - static_cast<int64_t>(v < static_cast<float>(i));
}

}  // namespace liuw::detail
